// chain_code: Freeman directions, round trips of traced borders, reported errors.
#include <doctest/doctest.h>

#include "contour/mask_fixture.hpp"
#include "silo/contour/chain_code.hpp"
#include "silo/contour/trace_contour.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

using silo::point2i;

TEST_CASE("contour: chain_code - codes follow Freeman's directions, up meaning up on screen") {
    const point2i steps[8] = {{1, 0}, {1, -1}, {0, -1}, {-1, -1}, {-1, 0}, {-1, 1}, {0, 1}, {1, 1}};
    for (std::uint8_t c = 0; c < 8; ++c) {
        CHECK(silo::chain_code_step(c) == steps[c]);
        CHECK(silo::chain_code_of(steps[c].x, steps[c].y) == c);
    }
    CHECK(silo::chain_code_of(0, 0) == -1);
    CHECK(silo::chain_code_of(2, 0) == -1);
    CHECK(silo::chain_code_of(1, -2) == -1);
}

TEST_CASE("contour: chain_code - a traced rectangle encodes and decodes") {
    silo::test::test_mask m(10, 6);
    m.fill_rect(2, 1, 6, 3);
    std::vector<std::byte> ws(silo::trace_contour_workspace_bytes(m.w, m.h));
    std::vector<point2i> pts(64);
    const auto tr = silo::trace_contour(m.view(), ws, pts);
    REQUIRE(tr.ok());
    pts.resize(tr.written);

    std::vector<std::uint8_t> codes(pts.size());
    const auto er = silo::encode_chain_code(pts, codes);
    REQUIRE(er.ok());
    CHECK(er.length == 12);
    // East x4, south x2, west x4, north x2: clockwise on screen.
    const std::vector<std::uint8_t> expected = {0, 0, 0, 0, 6, 6, 4, 4, 4, 4, 2, 2};
    CHECK(codes == expected);
    CHECK(silo::is_closed_chain(codes));
    CHECK(silo::chain_code_perimeter(codes) == doctest::Approx(12.0));

    std::vector<point2i> back(pts.size());
    const auto dr = silo::decode_chain_code(pts[0], codes, back);
    REQUIRE(dr.ok());
    CHECK(back == pts);
}

TEST_CASE("contour: chain_code - round trip on random traced blobs") {
    silo::test::rng g(77);
    for (int iter = 0; iter < 100; ++iter) {
        const silo::test::test_mask m = silo::test::random_mask(g, 3 + g.below(12), 3 + g.below(12), 0.6);
        std::vector<std::byte> ws(silo::trace_contour_workspace_bytes(m.w, m.h));
        std::vector<point2i> pts(silo::trace_contour_capacity_bound(m.w, m.h));
        const auto tr = silo::trace_contour(m.view(), ws, pts);
        if (!tr.ok()) continue;
        pts.resize(tr.written);
        std::vector<std::uint8_t> codes(pts.size());
        const auto er = silo::encode_chain_code(pts, codes);
        REQUIRE(er.ok());
        codes.resize(er.length); // a lone pixel has no codes
        CHECK(silo::is_closed_chain(codes));
        std::vector<point2i> back(pts.size());
        REQUIRE(silo::decode_chain_code(pts[0], codes, back).ok());
        CHECK(back == pts);
    }
}

TEST_CASE("contour: chain_code - a single point has no codes") {
    const std::vector<point2i> one = {{4, 5}};
    std::vector<std::uint8_t> codes(3, 99);
    const auto er = silo::encode_chain_code(one, codes);
    CHECK(er.ok());
    CHECK(er.length == 0);
    std::vector<point2i> back(2);
    const auto dr = silo::decode_chain_code({4, 5}, {}, back);
    CHECK(dr.ok());
    CHECK(dr.length == 1);
    CHECK(back[0] == point2i{4, 5});
}

TEST_CASE("contour: chain_code - gaps and short outputs are reported") {
    const std::vector<point2i> gap = {{0, 0}, {1, 0}, {3, 0}, {2, 1}};
    std::vector<std::uint8_t> codes(8);
    const auto r = silo::encode_chain_code(gap, codes);
    CHECK(r.status == silo::chain_status::not_adjacent);
    CHECK(r.index == 1);

    const std::vector<point2i> repeat = {{0, 0}, {0, 0}, {1, 0}};
    CHECK(silo::encode_chain_code(repeat, codes).status == silo::chain_status::not_adjacent);

    const std::vector<point2i> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    std::vector<std::uint8_t> two(2);
    const auto rs = silo::encode_chain_code(square, two);
    CHECK(rs.status == silo::chain_status::capacity_exceeded);
    CHECK(rs.length == 4);
    CHECK(two[0] == 0);
    CHECK(two[1] == 6);

    const std::vector<std::uint8_t> sq = {0, 6, 4, 2};
    std::vector<point2i> p3(3);
    const auto dr = silo::decode_chain_code({0, 0}, sq, p3);
    CHECK(dr.status == silo::chain_status::capacity_exceeded);
    CHECK(dr.length == 4);
    CHECK(p3[2] == point2i{1, 1});
    CHECK_FALSE(silo::is_closed_chain(std::span<const std::uint8_t>(sq.data(), 3)));
    CHECK(silo::chain_code_perimeter(std::vector<std::uint8_t>{1, 3, 5, 7}) == doctest::Approx(4.0 * std::sqrt(2.0)));
}
