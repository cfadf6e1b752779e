// round_to_long against std::lround itself: the halves, the neighbours of every half
// and of 2^23, both signs, and a sweep of the bit patterns.
#include "silo/base/rounding.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace {
float from_bits(std::uint32_t b) {
    float f;
    std::memcpy(&f, &b, sizeof f);
    return f;
}
} // namespace

TEST_CASE("base: round_to_long is std::lround on floats") {
    const float specials[] = {0.0f, -0.0f, 0.5f, -0.5f, 1.5f, -1.5f, 2.5f, -2.5f, 0.49999997f, -0.49999997f,
                              8388607.5f, -8388607.5f, 8388608.0f, -8388608.0f, 16777217.0f, 1e10f, -1e10f,
                              std::numeric_limits<float>::denorm_min(), 254.5f, 255.49998f};
    for (float x : specials) {
        CAPTURE(x);
        CHECK(silo::round_to_long(x) == std::lround(x));
        CHECK(silo::round_to_long(std::nextafter(x, 1e30f)) == std::lround(std::nextafter(x, 1e30f)));
        CHECK(silo::round_to_long(std::nextafter(x, -1e30f)) == std::lround(std::nextafter(x, -1e30f)));
    }
    for (int k = -300; k <= 300; ++k) { // every half from -150 to 150 and its neighbours
        const float h = 0.5f * static_cast<float>(k);
        CHECK(silo::round_to_long(h) == std::lround(h));
        CHECK(silo::round_to_long(std::nextafter(h, 1e30f)) == std::lround(std::nextafter(h, 1e30f)));
        CHECK(silo::round_to_long(std::nextafter(h, -1e30f)) == std::lround(std::nextafter(h, -1e30f)));
    }
    // Every 4099th bit pattern of finite floats below 2^40 in magnitude (lround's range here).
    std::size_t checked = 0, wrong = 0;
    for (std::uint64_t b = 0; b < 0x100000000ull; b += 4099) {
        const float x = from_bits(static_cast<std::uint32_t>(b));
        if (!std::isfinite(x) || std::fabs(x) > 1e12f) continue;
        ++checked;
        if (silo::round_to_long(x) != std::lround(x)) ++wrong;
    }
    CHECK(checked > 500000);
    CHECK(wrong == 0);
}
