// Silhouette descriptor: scale and position invariance, quantisation error, errors.
#include "support.hpp"

#include "silo/body/render_silhouette.hpp"
#include "silo/features/silhouette_descriptor.hpp"

#include <cmath>
#include <cstdlib>
#include <vector>

namespace {

// A stick figure: torso, two legs apart, one arm out.
std::vector<silo::part_shape> figure() {
    auto part = [](Eigen::Vector3d a, Eigen::Vector3d b, double r) {
        silo::part_shape p;
        p.a = a;
        p.b = b;
        p.u = Eigen::Vector3d::UnitZ();
        p.ra_u = p.ra_v = p.rb_u = p.rb_v = r;
        return p;
    };
    return {part({0, 0, 0}, {0, 0.5, 0}, 0.15),   part({0, 0.6, 0}, {0, 0.75, 0}, 0.1),
            part({0.1, 0, 0}, {0.25, -0.8, 0}, 0.07), part({-0.1, 0, 0}, {-0.2, -0.8, 0}, 0.07),
            part({0.15, 0.45, 0}, {0.7, 0.6, 0}, 0.05)};
}

struct described {
    silo::silhouette_descriptor d{};
    silo::silhouette_frame f{};
    silo::describe_status s{};
};

described render_and_describe(double scale, double cx, double cy, int w, int h) {
    std::vector<std::uint8_t> m(std::size_t(w) * h, 0);
    const auto parts = figure();
    silo::render_silhouette(parts, silo::ortho_camera{0, 0, scale, cx, cy}, {m.data(), w, h});
    std::vector<std::byte> ws(silo::describe_workspace_bytes(w, h));
    described r;
    r.s = silo::describe_silhouette(silo::mask_view(m.data(), w, h), ws, r.d, r.f);
    return r;
}

} // namespace

TEST_CASE("features: silhouette descriptor is (nearly) invariant to scale and position") {
    const described a = render_and_describe(100.0, 100.0, 100.0, 200, 220);
    const described b = render_and_describe(160.0, 150.0, 170.0, 320, 340);
    REQUIRE(a.s == silo::describe_status::ok);
    REQUIRE(b.s == silo::describe_status::ok);
    // Heights follow the scale (figure ~1.78 model units tall incl. radii).
    CHECK(b.f.height / a.f.height == doctest::Approx(1.6).epsilon(0.02));
    CHECK(silo::turning_distance_q(a.d.turning, b.d.turning) < 0.08f);
    double worst = 0;
    for (std::size_t i = 0; i < silo::descriptor_border_points; ++i)
        for (int k = 0; k < 2; ++k) worst = std::max(worst, double(std::abs(a.d.border[i][k] - b.d.border[i][k])));
    CHECK(worst <= 4); // 4/200 of the height
    // The first border point is the topmost: near the box top (y = -0.5 heights).
    CHECK(a.d.border[0][1] == doctest::Approx(-100).epsilon(0.03));
}

TEST_CASE("features: quantised turning distance agrees with the float distance") {
    std::vector<float> t1(128), t2(128);
    for (int i = 0; i < 128; ++i) {
        t1[i] = float(2 * 3.14159265 * i / 128 + 0.3 * std::sin(i * 0.2));
        t2[i] = float(2 * 3.14159265 * i / 128 + 0.3 * std::cos(i * 0.1));
    }
    std::uint8_t q1[128], q2[128];
    silo::quantize_turning(t1, q1);
    silo::quantize_turning(t2, q2);
    CHECK(silo::turning_distance_q(q1, q2) == doctest::Approx(silo::turning_distance(t1, t2)).epsilon(0.05));
}

TEST_CASE("features: describe reports an empty mask and a short workspace") {
    std::vector<std::uint8_t> m(64 * 64, 0);
    std::vector<std::byte> ws(silo::describe_workspace_bytes(64, 64));
    silo::silhouette_descriptor d{};
    silo::silhouette_frame f{};
    CHECK(silo::describe_silhouette(silo::mask_view(m.data(), 64, 64), ws, d, f) == silo::describe_status::empty);
    std::vector<std::byte> small(16);
    m[100] = 255;
    CHECK(silo::describe_silhouette(silo::mask_view(m.data(), 64, 64), small, d, f) ==
          silo::describe_status::workspace_too_small);
}
