// Renderer: exact shapes for simple parts, projection conventions, clipping.
#include "support.hpp"

#include "silo/body/ortho_camera.hpp"
#include "silo/body/render_silhouette.hpp"

#include <cmath>
#include <numbers>
#include <vector>

namespace {

int count(const std::vector<std::uint8_t>& m) {
    int n = 0;
    for (auto v : m) n += v ? 1 : 0;
    return n;
}

} // namespace

TEST_CASE("render: a sphere projects to a disc of the right area at any view") {
    const int w = 200, h = 200;
    silo::part_shape s;
    s.a = s.b = Eigen::Vector3d(0, 0, 0);
    s.ra_u = s.ra_v = s.rb_u = s.rb_v = 1.0;
    for (double az : {0.0, 0.7, 2.0}) {
        for (double el : {0.0, 0.5}) {
            std::vector<std::uint8_t> m(w * h, 0);
            silo::ortho_camera cam{az, el, 40.0, 100.0, 100.0};
            silo::render_part(s, cam, {m.data(), w, h});
            const double area = std::numbers::pi * 40.0 * 40.0;
            CHECK(std::abs(count(m) - area) / area < 0.01);
        }
    }
}

TEST_CASE("render: a cylinder-like part seen side-on covers length x width plus its caps") {
    const int w = 300, h = 100;
    silo::part_shape s;
    s.a = Eigen::Vector3d(-1, 0, 0);
    s.b = Eigen::Vector3d(1, 0, 0);
    s.u = Eigen::Vector3d(0, 1, 0);
    s.ra_u = s.ra_v = s.rb_u = s.rb_v = 0.25;
    std::vector<std::uint8_t> m(w * h, 0);
    silo::ortho_camera cam{0, 0, 100.0, 150.0, 50.0}; // front view: x along image x
    silo::render_part(s, cam, {m.data(), w, h});
    // Body 200 x 50 px plus two half-discs of radius 25 px; scallops cost < 3% of the radius.
    const double expected = 200.0 * 50.0 + std::numbers::pi * 25.0 * 25.0;
    CHECK(std::abs(count(m) - expected) / expected < 0.02);
    // Its extent: x in [25, 275), y in [25, 75).
    CHECK(m[50 * w + 26] != 0);
    CHECK(m[50 * w + 23] == 0);
    CHECK(m[50 * w + 273] != 0);
    CHECK(m[50 * w + 276] == 0);
    CHECK(m[26 * w + 150] != 0);
    CHECK(m[23 * w + 150] == 0);
}

TEST_CASE("render: camera conventions (front, side, up is image-up, depth away from camera)") {
    silo::ortho_camera front{0, 0, 10.0, 50.0, 50.0};
    // Performer's left (+X) is image right in the front view; up (+Y) is image up (smaller y).
    CHECK(front.project({1, 0, 0}).x() == doctest::Approx(60));
    CHECK(front.project({0, 1, 0}).y() == doctest::Approx(40));
    // The camera is on +Z: a point nearer the camera (+Z) has smaller depth.
    CHECK(front.project({0, 0, 1}).z() == doctest::Approx(-10));
    silo::ortho_camera side{std::numbers::pi / 2, 0, 10.0, 50.0, 50.0};
    // From the performer's left, forward (+Z) is image left.
    CHECK(side.project({0, 0, 1}).x() == doctest::Approx(40));
    CHECK(side.project({1, 0, 0}).z() == doctest::Approx(-10));
    silo::ortho_camera above{0, std::numbers::pi / 2, 10.0, 50.0, 50.0};
    // Looking straight down from +Y: forward (+Z) is image down.
    CHECK(above.project({0, 0, 1}).y() == doctest::Approx(60));
}

TEST_CASE("render: parts outside the image are clipped, degenerate parts are safe") {
    const int w = 20, h = 10;
    std::vector<std::uint8_t> m(w * h, 0);
    silo::part_shape s;
    s.a = Eigen::Vector3d(-100, 0, 0);
    s.b = Eigen::Vector3d(100, 0, 0);
    s.ra_u = s.ra_v = s.rb_u = s.rb_v = 0.2;
    silo::ortho_camera cam{0, 0, 10.0, 10.0, 5.0};
    silo::render_part(s, cam, {m.data(), w, h}); // spans far past both sides
    CHECK(count(m) == w * 4);                     // rows 3..6 (centres 3.5..6.5 within 5 +- 2)
    silo::part_shape zero;                        // zero radius: draws nothing
    std::vector<std::uint8_t> m2(w * h, 0);
    silo::render_part(zero, cam, {m2.data(), w, h});
    CHECK(count(m2) == 0);
}
