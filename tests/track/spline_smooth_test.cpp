// Spline smoothing: exact on quadratics, continuous, reduces noise, block layout.
#include "support.hpp"

#include "silo/track/spline_smooth.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

TEST_CASE("spline: block layout (11 frames, overlap 5)") {
    CHECK(silo::spline_block_count(0) == 0);
    CHECK(silo::spline_block_count(5) == 1);
    CHECK(silo::spline_block_count(11) == 1);
    CHECK(silo::spline_block_count(12) == 2);
    CHECK(silo::spline_block_count(17) == 2);
    CHECK(silo::spline_block_count(18) == 3);
    CHECK(silo::spline_block_start(1, 17) == 6);
    CHECK(silo::spline_block_start(1, 12) == 1); // last block aligned to the end
    CHECK(silo::spline_block_start(2, 18) == 7);
    CHECK(silo::spline_coefficient_count(100, 38) == silo::spline_block_count(100) * 3 * 38);
}

TEST_CASE("spline: a quadratic per parameter is reproduced exactly") {
    for (std::size_t n : {3u, 7u, 11u, 12u, 29u, 100u}) {
        const std::size_t d = 3;
        std::vector<double> v(n * d), out(n * d), c(silo::spline_coefficient_count(n, d));
        for (std::size_t f = 0; f < n; ++f) {
            const double t = static_cast<double>(f);
            v[f * d + 0] = 2.0;
            v[f * d + 1] = 0.5 * t - 3.0;
            v[f * d + 2] = 0.01 * t * t - 0.2 * t + 1.0;
        }
        REQUIRE(silo::smooth_spline(v, n, d, c, out) == silo::spline_status::ok);
        for (std::size_t i = 0; i < n * d; ++i) CHECK(out[i] == doctest::Approx(v[i]).epsilon(1e-9));
    }
}

TEST_CASE("spline: noise is reduced and the result is continuous") {
    const std::size_t n = 200, d = 1;
    std::mt19937 rng(99);
    std::normal_distribution<double> noise(0.0, 0.05);
    std::vector<double> truth(n), v(n), out(n), c(silo::spline_coefficient_count(n, d));
    for (std::size_t f = 0; f < n; ++f) {
        truth[f] = std::sin(0.05 * static_cast<double>(f));
        v[f] = truth[f] + noise(rng);
    }
    REQUIRE(silo::smooth_spline(v, n, d, c, out) == silo::spline_status::ok);
    double err_in = 0, err_out = 0, max_step = 0;
    for (std::size_t f = 0; f < n; ++f) {
        err_in += (v[f] - truth[f]) * (v[f] - truth[f]);
        err_out += (out[f] - truth[f]) * (out[f] - truth[f]);
        if (f) max_step = std::max(max_step, std::abs(out[f] - out[f - 1]));
    }
    CHECK(err_out < 0.35 * err_in);
    CHECK(max_step < 0.1); // the true signal moves <= 0.05 a frame; no jumps at block seams
}

TEST_CASE("spline: bad options and short buffers are reported") {
    std::vector<double> v(30), out(30), c(3);
    silo::spline_options bad;
    bad.overlap = 11;
    CHECK(silo::smooth_spline(v, 30, 1, c, out, bad) == silo::spline_status::bad_options);
    CHECK(silo::smooth_spline(v, 30, 1, c, out) == silo::spline_status::buffer_too_small);
    std::vector<double> two = {1.0, 5.0}, out2(2);
    CHECK(silo::smooth_spline(two, 2, 1, c, out2) == silo::spline_status::ok);
    CHECK(out2[1] == 5.0); // too short to smooth: copied
}

TEST_CASE("spline: unwrap_angles removes 2 pi jumps") {
    std::vector<double> a = {3.0, -3.1, -2.9, 3.1};
    silo::unwrap_angles(a, 4, 1, 0);
    CHECK(a[1] == doctest::Approx(-3.1 + 2 * std::numbers::pi));
    CHECK(a[3] == doctest::Approx(3.1));
    for (std::size_t i = 1; i < a.size(); ++i) CHECK(std::abs(a[i] - a[i - 1]) < std::numbers::pi);
}
