// resample_contour: equal arc-length spacing, start point kept, degenerate input.
#include <doctest/doctest.h>

#include "contour/mask_fixture.hpp"
#include "silo/contour/resample_contour.hpp"
#include "silo/contour/trace_contour.hpp"

#include <cmath>
#include <vector>

using silo::point2f;
using silo::point2i;

TEST_CASE("contour: resample_contour - a square is cut into equal steps from its first point") {
    const std::vector<point2i> sq = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
    std::vector<point2f> out(8);
    const auto r = silo::resample_contour(sq, out);
    REQUIRE(r.ok());
    CHECK(r.perimeter == doctest::Approx(16.0));
    const std::vector<point2f> expected = {{0, 0}, {2, 0}, {4, 0}, {4, 2}, {4, 4}, {2, 4}, {0, 4}, {0, 2}};
    for (std::size_t i = 0; i < 8; ++i) {
        CAPTURE(i);
        CHECK(out[i].x == doctest::Approx(expected[i].x));
        CHECK(out[i].y == doctest::Approx(expected[i].y));
    }
}

TEST_CASE("contour: resample_contour - points along a traced disk are equally spaced in arc length") {
    silo::test::test_mask m(64, 64);
    silo::test::fill_disk(m, 31.5, 30.0, 25.0);
    std::vector<std::byte> ws(silo::trace_contour_workspace_bytes(m.w, m.h));
    std::vector<point2i> pts(4096);
    const auto tr = silo::trace_contour(m.view(), ws, pts);
    REQUIRE(tr.ok());
    pts.resize(tr.written);
    for (const std::size_t n : {128u, 150u}) {
        std::vector<point2f> out(n);
        const auto r = silo::resample_contour(pts, out);
        REQUIRE(r.ok());
        CHECK(out[0] == silo::to_point2f(pts[0]));
        const double step = r.perimeter / static_cast<double>(n);
        double chord_sum = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const point2f a = out[i], b = out[(i + 1) % n];
            const double c = std::hypot(b.x - a.x, b.y - a.y);
            CHECK(c <= step + 1e-4); // a chord never exceeds the arc it spans
            chord_sum += c;
        }
        CHECK(chord_sum / static_cast<double>(n) == doctest::Approx(step).epsilon(0.03));
    }
}

TEST_CASE("contour: resample_contour - float input, repeated points and a lone point") {
    const std::vector<point2f> line = {{0, 0}, {0, 0}, {3, 0}, {3, 0}};
    std::vector<point2f> out(6);
    const auto r = silo::resample_contour(line, out);
    REQUIRE(r.ok());
    CHECK(r.perimeter == doctest::Approx(6.0));
    CHECK(out[1].x == doctest::Approx(1.0));
    CHECK(out[3].x == doctest::Approx(3.0));
    CHECK(out[5].x == doctest::Approx(1.0));

    const std::vector<point2i> one = {{7, 2}};
    const auto r1 = silo::resample_contour(one, out);
    CHECK(r1.ok());
    CHECK(r1.perimeter == 0.0f);
    for (const point2f p : out) CHECK(p == point2f{7, 2});
}

TEST_CASE("contour: resample_contour - empty input and zero count are reported") {
    std::vector<point2f> out(4);
    CHECK(silo::resample_contour(std::span<const point2i>{}, out).status == silo::resample_status::empty_input);
    const std::vector<point2i> sq = {{0, 0}, {1, 0}};
    CHECK(silo::resample_contour(sq, std::span<point2f>{}).status == silo::resample_status::bad_count);
}
