// image_view: addressing with a stride, const conversion, guarded reads, validity.
#include <doctest/doctest.h>

#include "silo/base/image_view.hpp"

#include <cstdint>
#include <vector>

TEST_CASE("base: image_view addresses pixels through the stride") {
    std::vector<std::uint8_t> buf(5 * 3, 0); // 4 x 3 image, stride 5
    const silo::mutable_mask_view m(buf.data(), 4, 3, 5);
    m.at(3, 2) = 7;
    m.at(0, 1) = 9;
    CHECK(buf[2 * 5 + 3] == 7);
    CHECK(buf[1 * 5 + 0] == 9);
    CHECK(m.row(1)[0] == 9);
    CHECK(m.pixel_count() == 12);
    CHECK(m.contains(3, 2));
    CHECK_FALSE(m.contains(4, 2));
    CHECK_FALSE(m.contains(-1, 0));
    CHECK_FALSE(m.contains(0, 3));
}

TEST_CASE("base: image_view converts to const and reads guarded") {
    std::vector<float> buf(6, 1.5f);
    const silo::mutable_float_view m(buf.data(), 3, 2);
    const silo::float_view c = m; // mutable -> const
    CHECK(c.stride == 3);
    CHECK(c.at(2, 1) == 1.5f);
    CHECK(c.value_or(2, 1, -1.0f) == 1.5f);
    CHECK(c.value_or(3, 1, -1.0f) == -1.0f);
    CHECK(c.value_or(0, -1, -2.0f) == -2.0f);
}

TEST_CASE("base: image_view validity") {
    std::uint8_t px = 0;
    CHECK(silo::mask_view{}.is_valid());
    CHECK(silo::mask_view{}.empty());
    CHECK(silo::mask_view(&px, 1, 1).is_valid());
    CHECK_FALSE(silo::mask_view(nullptr, 2, 2).is_valid());
    CHECK_FALSE(silo::mask_view(&px, 2, 2, 1).is_valid()); // stride shorter than a row
    CHECK_FALSE(silo::mask_view(&px, -1, 2).is_valid());
    CHECK(silo::mask_view(nullptr, 0, 5).is_valid());
    CHECK(silo::mask_view(nullptr, 0, 5).pixel_count() == 0);
}
