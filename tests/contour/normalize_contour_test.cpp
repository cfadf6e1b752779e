// normalize_contour: signed area sign convention, centroid, frame round trip, invariance.
#include <doctest/doctest.h>

#include "silo/contour/normalize_contour.hpp"

#include <vector>

using silo::point2f;
using silo::point2i;

TEST_CASE("contour: normalize_contour - signed area is positive clockwise on screen") {
    const std::vector<point2i> cw = {{0, 0}, {4, 0}, {4, 2}, {0, 2}}; // right, down, left, up
    const std::vector<point2i> ccw = {{0, 0}, {0, 2}, {4, 2}, {4, 0}};
    CHECK(silo::signed_area(cw) == doctest::Approx(8.0));
    CHECK(silo::signed_area(ccw) == doctest::Approx(-8.0));
    CHECK(silo::signed_area(std::span<const point2i>{}) == 0.0);
}

TEST_CASE("contour: normalize_contour - centroid and bounds") {
    const std::vector<point2f> tri = {{0, 0}, {6, 0}, {0, 3}};
    const point2f c = silo::contour_centroid(tri);
    CHECK(c.x == doctest::Approx(2.0));
    CHECK(c.y == doctest::Approx(1.0));
    const std::vector<point2i> line = {{1, 1}, {5, 1}, {3, 1}};
    const point2f cl = silo::contour_centroid(line); // zero area: vertex mean
    CHECK(cl.x == doctest::Approx(3.0));
    CHECK(cl.y == doctest::Approx(1.0));
    const silo::box2f b = silo::contour_bounds(tri);
    CHECK(b.width() == 6.0f);
    CHECK(b.height() == 3.0f);
}

TEST_CASE("contour: normalize_contour - the normal frame removes position and scale") {
    const std::vector<point2f> a = {{10, 10}, {14, 10}, {14, 20}, {10, 20}};
    std::vector<point2f> b;
    for (const point2f p : a) b.push_back({p.x * 2.5f + 7.0f, p.y * 2.5f - 3.0f});
    const silo::contour_frame fa = silo::measure_contour_frame(a);
    const silo::contour_frame fb = silo::measure_contour_frame(b);
    CHECK(fa.scale == doctest::Approx(10.0));
    CHECK(fb.scale == doctest::Approx(25.0));
    std::vector<point2f> na(4), nb(4), back(4);
    CHECK(silo::normalize_contour(a, fa, na) == 4);
    CHECK(silo::normalize_contour(b, fb, nb) == 4);
    for (std::size_t i = 0; i < 4; ++i) {
        CHECK(na[i].x == doctest::Approx(nb[i].x));
        CHECK(na[i].y == doctest::Approx(nb[i].y));
    }
    const silo::box2f nbx = silo::contour_bounds(na);
    CHECK(nbx.height() == doctest::Approx(1.0));
    const point2f c = silo::contour_centroid(na);
    CHECK(c.x == doctest::Approx(0.0));
    CHECK(c.y == doctest::Approx(0.0));
    // Library -> image: put a's normalised shape into b's frame.
    CHECK(silo::denormalize_contour(na, fb, back) == 4);
    for (std::size_t i = 0; i < 4; ++i) {
        CHECK(back[i].x == doctest::Approx(b[i].x));
        CHECK(back[i].y == doctest::Approx(b[i].y));
    }
}

TEST_CASE("contour: normalize_contour - degenerate contours get a usable frame") {
    const silo::contour_frame e = silo::measure_contour_frame(std::span<const point2f>{});
    CHECK(e.scale == 1.0f);
    const std::vector<point2i> flat = {{0, 5}, {8, 5}};
    CHECK(silo::measure_contour_frame(flat).scale == 8.0f);
    const std::vector<point2i> dot = {{3, 3}};
    CHECK(silo::measure_contour_frame(dot).scale == 1.0f);
    std::vector<point2f> small(1);
    CHECK(silo::normalize_contour(flat, silo::contour_frame{}, small) == 1); // truncated to the output
}
