// Refinement (paper §2.4, Eq. 6): the simplex, the rendered-pose energy and
// one spline block refined against masks of a real walk.
#include "support.hpp"
#include "retargeted_trial.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/render_silhouette.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion_retarget.hpp"
#include "silo/track/nelder_mead.hpp"
#include "silo/track/refine.hpp"
#include "silo/track/silhouette_energy.hpp"

#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <algorithm>
#include <vector>

namespace {

constexpr int W = 240, H = 240;

std::vector<std::uint8_t> render_mask(const silo::pose_vector& q) {
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    silo::body_pose_frames fk;
    silo::forward_kinematics(dims, q, fk);
    std::array<silo::part_shape, silo::body_part_count> shapes;
    silo::body_part_shapes(dims, fk, shapes);
    std::vector<std::uint8_t> m(std::size_t(W) * H, 0);
    silo::ortho_camera cam;
    cam.scale = q[silo::index(silo::pose_parameter::image_scale)];
    cam.cx = q[silo::index(silo::pose_parameter::image_tx)];
    cam.cy = q[silo::index(silo::pose_parameter::image_ty)];
    silo::render_silhouette(shapes, cam, {m.data(), W, H});
    return m;
}

// 16_15 (a walk kept out of the library), every 2nd frame from 40, side view, figure ~150 px.
std::vector<silo::pose_vector> walk_poses(std::size_t count) {
    const std::vector<silo::pose_vector> all = silo::test::retargeted_trial("data/eval/mocap/asf-amc/16/16_15.amc");
    std::vector<silo::pose_vector> out;
    for (std::size_t i = 40; i < all.size() && out.size() < count; i += 2) {
        silo::pose_vector q = all[i];
        q[silo::index(silo::pose_parameter::torso_yaw)] -= std::numbers::pi / 2;
        q[silo::index(silo::pose_parameter::image_tx)] = 120;
        q[silo::index(silo::pose_parameter::image_ty)] = 120;
        q[silo::index(silo::pose_parameter::image_scale)] = 150.0 / 1.75;
        out.push_back(q);
    }
    REQUIRE(out.size() == count);
    return out;
}

} // namespace

TEST_CASE("nelder-mead: minimises a shifted, scaled quadratic and a Rosenbrock valley; respects its budget") {
    silo::nelder_mead<8> nm;
    std::array<double, 4> x{0, 0, 0, 0};
    const std::array<double, 4> step{0.5, 0.5, 0.5, 0.5};
    auto quad = [](std::span<const double> v) {
        return (v[0] - 1) * (v[0] - 1) + 4 * (v[1] + 2) * (v[1] + 2) + 0.5 * (v[2] - 0.3) * (v[2] - 0.3) + v[3] * v[3];
    };
    silo::nelder_mead_options o;
    o.max_evaluations = 2000;
    o.f_tolerance = 1e-12;
    const auto r = nm.minimize(x, step, quad, o);
    CHECK(r.value < 1e-8);
    CHECK(x[0] == doctest::Approx(1).epsilon(1e-3));
    CHECK(x[1] == doctest::Approx(-2).epsilon(1e-3));
    CHECK(r.start_value == doctest::Approx(quad(std::array<double, 4>{0, 0, 0, 0})));

    std::array<double, 2> y{-1.2, 1.0};
    const std::array<double, 2> ystep{0.1, 0.1};
    auto rosen = [](std::span<const double> v) { return 100 * std::pow(v[1] - v[0] * v[0], 2) + std::pow(1 - v[0], 2); };
    const auto r2 = nm.minimize(y, ystep, rosen, o);
    CHECK(r2.value < 1e-6);
    CHECK(y[0] == doctest::Approx(1).epsilon(1e-2));

    std::size_t calls = 0;
    std::array<double, 4> z{3, 3, 3, 3};
    o.max_evaluations = 37;
    const auto r3 = nm.minimize(z, step, [&](std::span<const double> v) { ++calls; return quad(v); }, o);
    CHECK(calls == r3.evaluations);
    CHECK(calls <= 37 + 4); // a shrink in progress may finish its n points
    CHECK(r3.value < r3.start_value);
}

TEST_CASE("silhouette energy: zero for the pose that made the mask, growing with a shift, large for a wrong pose") {
    const auto poses = walk_poses(12);
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    const auto mask = render_mask(poses[0]);
    const std::size_t max_roi = std::size_t(W) * H;
    std::vector<std::byte> storage(silo::refinement_observation_bytes(max_roi)),
        scratch(std::max(silo::silhouette_energy_workspace_bytes(max_roi, W),
                                  silo::refinement_observe_workspace_bytes(W, H)));
    silo::refinement_observation obs;
    REQUIRE(silo::observe_for_refinement({mask.data(), W, H}, storage, scratch, max_roi, obs));
    CHECK(obs.border_count > 100);
    CHECK(silo::silhouette_energy(dims, poses[0], obs, scratch) < 0.1f); // pin holes of the render are filled in the observation
    float last = 0;
    for (const double dx : {1.0, 3.0, 6.0}) {
        silo::pose_vector q = poses[0];
        q[silo::index(silo::pose_parameter::image_tx)] += dx;
        const float e = silo::silhouette_energy(dims, q, obs, scratch);
        CAPTURE(dx);
        CHECK(e > last);
        CHECK(e < 2.0 * dx + 0.5); // each direction averages at most the shift
        last = e;
    }
    // Another phase of the walk: a different silhouette.
    CHECK(silo::silhouette_energy(dims, poses[6], obs, scratch) > 1.0f);
    // Segmentation noise (2% of the pixels flipped, the synthetic experiment's "noisy"): specks and
    // holes are not border, so the pose that made the mask still fits to within a pixel.
    {
        std::vector<std::uint8_t> noisy = mask;
        std::mt19937 rng(7);
        std::bernoulli_distribution flip(0.02);
        for (auto& v : noisy)
            if (flip(rng)) v = v ? 0 : 255;
        silo::refinement_observation nobs;
        std::vector<std::byte> nstorage(storage.size());
        REQUIRE(silo::observe_for_refinement({noisy.data(), W, H}, nstorage, scratch, max_roi, nobs));
        CHECK(nobs.width < W / 2); // the region is the person's, not the speckled frame's
        CHECK(silo::silhouette_energy(dims, poses[0], nobs, scratch) < 1.0f);
    }
    // An empty mask has no observation.
    const std::vector<std::uint8_t> empty(std::size_t(W) * H, 0);
    CHECK_FALSE(silo::observe_for_refinement({empty.data(), W, H}, storage, scratch, max_roi, obs));
    // A region larger than the storage was sized for is refused, not overrun.
    CHECK_FALSE(silo::observe_for_refinement({mask.data(), W, H}, storage, scratch, 100, obs));
}

TEST_CASE("refinement: a spline block knocked off the walk's masks is pulled back towards them") {
    constexpr std::size_t n = 11, d = silo::pose_parameter_count;
    const auto poses = walk_poses(n);
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    const std::size_t max_roi = std::size_t(W) * H;
    std::vector<std::vector<std::uint8_t>> masks;
    std::vector<std::vector<std::byte>> storage(n, std::vector<std::byte>(silo::refinement_observation_bytes(max_roi)));
    std::vector<std::byte> scratch(std::max(silo::silhouette_energy_workspace_bytes(max_roi, W),
                                  silo::refinement_observe_workspace_bytes(W, H)));
    std::vector<silo::refinement_observation> obs(n);
    std::vector<const silo::refinement_observation*> ptr(n);
    for (std::size_t f = 0; f < n; ++f) {
        masks.push_back(render_mask(poses[f]));
        REQUIRE(silo::observe_for_refinement({masks[f].data(), W, H}, storage[f], scratch, max_roi, obs[f]));
        ptr[f] = &obs[f];
    }
    std::vector<double> values(n * d);
    for (std::size_t f = 0; f < n; ++f)
        for (std::size_t j = 0; j < d; ++j) values[f * d + j] = poses[f][int(j)];
    silo::unwrap_angles(values, n, d, 0);
    std::vector<double> coeffs(silo::spline_coefficient_count(n, d));
    REQUIRE(silo::fit_spline_blocks(values, n, d, coeffs) == silo::spline_status::ok);
    const std::vector<double> fitted = coeffs;
    // Knock the block off: knees bent 0.2 rad more, the figure 4 px to the right, the torso leaning.
    const std::size_t knee = std::size_t(silo::index(silo::pose_parameter::l_knee_flexion));
    const std::size_t tx = std::size_t(silo::index(silo::pose_parameter::image_tx));
    const std::size_t pitch = std::size_t(silo::index(silo::pose_parameter::torso_pitch));
    coeffs[knee] += 0.2;
    coeffs[tx] += 4.0;
    coeffs[pitch] += 0.1;

    auto nm = std::make_unique<silo::nelder_mead<2 * silo::default_refined_parameters.size()>>();
    silo::refine_options ro;
    ro.search.max_evaluations = 800;
    const silo::refine_block_report r = silo::refine_spline_block(dims, coeffs, n, 0, ptr, scratch, *nm, ro);
    MESSAGE("block zeta " << r.before << " px -> " << r.after << " px in " << r.evaluations << " evaluations");
    CHECK(r.frames == n);
    CHECK(r.evaluations <= 800 + 2 * silo::default_refined_parameters.size());
    CHECK(r.before > 2.0);
    CHECK(r.after < 0.5 * r.before);
    CHECK(std::abs(coeffs[tx] - fitted[tx]) < 2.0);
    // The 20 points of the refined block against those of the fitted one (the truth, up to the fit).
    auto point_rms = [&](const std::vector<double>& c) {
        double sum = 0;
        for (std::size_t f = 0; f < n; ++f) {
            std::array<double, d> a{}, b{};
            silo::evaluate_spline_frame(c, n, d, f, a.data());
            silo::evaluate_spline_frame(fitted, n, d, f, b.data());
            silo::pose_vector qa, qb;
            for (std::size_t j = 0; j < d; ++j) {
                qa[int(j)] = a[j];
                qb[int(j)] = b[j];
            }
            silo::body_pose_frames fa, fb;
            silo::forward_kinematics(dims, qa, fa);
            silo::forward_kinematics(dims, qb, fb);
            for (std::size_t k = 0; k < silo::point_count; ++k) {
                const Eigen::Vector2d pa = silo::to_image(fa.points[k], qa), pb = silo::to_image(fb.points[k], qb);
                sum += (pa - pb).squaredNorm();
            }
        }
        return std::sqrt(sum / double(n * silo::point_count));
    };
    std::vector<double> knocked = fitted;
    knocked[knee] += 0.2;
    knocked[tx] += 4.0;
    knocked[pitch] += 0.1;
    const double rms_before = point_rms(knocked), rms_after = point_rms(coeffs);
    MESSAGE("image RMS of the 20 points against the fit: " << rms_before << " px -> " << rms_after << " px");
    CHECK(rms_after < 0.5 * rms_before);

    // Frames without an observation do not count; a block with none is left alone.
    std::vector<const silo::refinement_observation*> none(n, nullptr);
    const std::vector<double> before = coeffs;
    const silo::refine_block_report r0 = silo::refine_spline_block(dims, coeffs, n, 0, none, scratch, *nm, ro);
    CHECK(r0.frames == 0);
    CHECK(coeffs == before);
}
