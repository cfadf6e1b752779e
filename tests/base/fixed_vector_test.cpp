// fixed_vector / vector_ref: capacity is reported, never exceeded, never allocated.
#include <doctest/doctest.h>

#include "silo/base/fixed_vector.hpp"

#include <array>
#include <span>

namespace {
// An algorithm written once against the capacity-erased base.
std::size_t fill_squares(silo::vector_ref<int>& out, int n) {
    out.clear();
    for (int i = 0; i < n; ++i)
        if (!out.push_back(i * i)) break;
    return out.size();
}
} // namespace

TEST_CASE("base: fixed_vector push_back returns false when full") {
    silo::fixed_vector<int, 3> v;
    CHECK(v.empty());
    CHECK(v.capacity() == 3);
    CHECK(v.push_back(1));
    CHECK(v.push_back(2));
    CHECK(v.push_back(3));
    CHECK(v.full());
    CHECK_FALSE(v.push_back(4));
    CHECK(v.size() == 3);
    CHECK(v.back() == 3);
    v.pop_back();
    CHECK(v.size() == 2);
    CHECK(v.available() == 1);
    int sum = 0;
    for (int x : v) sum += x;
    CHECK(sum == 3);
}

TEST_CASE("base: fixed_vector resize, assign and set_size respect the capacity") {
    silo::fixed_vector<int, 4> v;
    CHECK(v.resize(3, 7));
    CHECK(v[2] == 7);
    CHECK_FALSE(v.resize(5));
    CHECK(v.size() == 3);
    const std::array<int, 5> five{1, 2, 3, 4, 5};
    CHECK_FALSE(v.assign(five));
    CHECK(v.size() == 3); // unchanged
    CHECK(v.assign(std::span<const int>(five.data(), 4)));
    CHECK(v.back() == 4);
    CHECK(v.storage().size() == 4);
    CHECK(v.set_size(1));
    CHECK_FALSE(v.set_size(9));
    CHECK(v.size() == 1);
}

TEST_CASE("base: fixed_vector copies are independent") {
    silo::fixed_vector<int, 4> a;
    a.push_back(1);
    a.push_back(2);
    silo::fixed_vector<int, 4> b = a;
    b[0] = 10;
    b.push_back(3);
    CHECK(a[0] == 1);
    CHECK(a.size() == 2);
    CHECK(b.size() == 3);
    CHECK(b.data() != a.data());
    a = b;
    CHECK(a[0] == 10);
    CHECK(a.size() == 3);
}

TEST_CASE("base: vector_ref erases the capacity and wraps caller buffers") {
    silo::fixed_vector<int, 2> small;
    silo::fixed_vector<int, 8> big;
    CHECK(fill_squares(small, 5) == 2);
    CHECK(fill_squares(big, 5) == 5);
    CHECK(big[4] == 16);

    std::array<int, 3> buf{};
    silo::vector_ref<int> ext(buf.data(), buf.size());
    CHECK(fill_squares(ext, 10) == 3);
    CHECK(buf[2] == 4);
    const std::span<const int> s = ext;
    CHECK(s.size() == 3);
}
