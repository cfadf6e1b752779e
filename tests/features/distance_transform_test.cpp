// distance_transform: exact against exhaustive search on many small random masks (fixed
// seeds), the labels, point seeds, strides, the empty case and reported errors.
#include <doctest/doctest.h>

#include "contour/mask_fixture.hpp"
#include "silo/features/distance_transform.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

using silo::point2i;
using silo::test::test_mask;

namespace {

struct dt_out {
    std::vector<float> d;
    std::vector<std::int32_t> lab;
    silo::dt_status st = silo::dt_status::ok;
};

dt_out run(const test_mask& m, bool squared, silo::dt_seeds seeds = silo::dt_seeds::nonzero) {
    dt_out o;
    o.d.assign(static_cast<std::size_t>(m.w * m.h), -1.0f);
    o.lab.assign(o.d.size(), -2);
    std::vector<std::byte> ws(silo::distance_transform_workspace_bytes(m.w, m.h));
    const silo::mutable_float_view out(o.d.data(), m.w, m.h);
    const silo::mutable_index_view lab(o.lab.data(), m.w, m.h);
    o.st = squared ? silo::distance_transform_sq(m.view(), ws, out, lab, seeds) : silo::distance_transform(m.view(), ws, out, lab, seeds);
    return o;
}

// Exhaustive: squared distance to the nearest seed, or -1 when there is none.
std::vector<long> brute_sq(const test_mask& m, bool seed_nonzero) {
    std::vector<long> r(static_cast<std::size_t>(m.w * m.h), -1);
    for (int y = 0; y < m.h; ++y)
        for (int x = 0; x < m.w; ++x) {
            long best = -1;
            for (int sy = 0; sy < m.h; ++sy)
                for (int sx = 0; sx < m.w; ++sx) {
                    if (m.get(sx, sy) != seed_nonzero) continue;
                    const long d = static_cast<long>(sx - x) * (sx - x) + static_cast<long>(sy - y) * (sy - y);
                    if (best < 0 || d < best) best = d;
                }
            r[static_cast<std::size_t>(y * m.w + x)] = best;
        }
    return r;
}

void check_against_brute(const test_mask& m, bool seed_nonzero) {
    const silo::dt_seeds seeds = seed_nonzero ? silo::dt_seeds::nonzero : silo::dt_seeds::zero;
    const std::vector<long> ref = brute_sq(m, seed_nonzero);
    const dt_out sq = run(m, true, seeds);
    const dt_out d = run(m, false, seeds);
    REQUIRE(sq.st == silo::dt_status::ok);
    REQUIRE(d.st == silo::dt_status::ok);
    bool exact = true, dist_ok = true, labels_ok = true;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        if (ref[i] < 0) {
            exact = exact && std::isinf(sq.d[i]) && std::isinf(d.d[i]);
            labels_ok = labels_ok && sq.lab[i] == -1;
            continue;
        }
        exact = exact && sq.d[i] == static_cast<float>(ref[i]);
        dist_ok = dist_ok && std::fabs(d.d[i] - std::sqrt(static_cast<float>(ref[i]))) <= 1e-5f * (1.0f + d.d[i]);
        // The label names a seed at exactly the minimal distance (any one of several ties).
        const std::int32_t l = sq.lab[i];
        if (l < 0 || l >= m.w * m.h) {
            labels_ok = false;
            continue;
        }
        const int lx = l % m.w, ly = l / m.w;
        const int x = static_cast<int>(i) % m.w, y = static_cast<int>(i) / m.w;
        labels_ok = labels_ok && m.get(lx, ly) == seed_nonzero &&
                    static_cast<long>(lx - x) * (lx - x) + static_cast<long>(ly - y) * (ly - y) == ref[i];
        labels_ok = labels_ok && d.lab[i] == sq.lab[i];
    }
    CHECK(exact);
    CHECK(dist_ok);
    CHECK(labels_ok);
}

} // namespace

TEST_CASE("features: distance_transform - exact against brute force on random masks") {
    silo::test::rng g(0xD15Cu);
    const double densities[] = {0.005, 0.02, 0.08, 0.3, 0.6, 0.95};
    for (int iter = 0; iter < 400; ++iter) {
        const int w = 1 + g.below(24), h = 1 + g.below(24);
        const test_mask m = silo::test::random_mask(g, w, h, densities[iter % 6]);
        CAPTURE(iter);
        CAPTURE(w);
        CAPTURE(h);
        check_against_brute(m, true);
    }
}

TEST_CASE("features: distance_transform - zero pixels as seeds (distance to the closest zero pixel)") {
    silo::test::rng g(42);
    for (int iter = 0; iter < 100; ++iter) {
        const int w = 1 + g.below(20), h = 1 + g.below(20);
        const test_mask m = silo::test::random_mask(g, w, h, 0.85);
        CAPTURE(iter);
        check_against_brute(m, false);
    }
}

TEST_CASE("features: distance_transform - wide and tall images with a single seed") {
    for (const auto& [w, h, sx, sy] : {std::array<int, 4>{64, 1, 0, 0}, std::array<int, 4>{1, 64, 0, 63},
                                      std::array<int, 4>{97, 3, 50, 2}, std::array<int, 4>{5, 80, 4, 0}}) {
        test_mask m(w, h);
        m.set(sx, sy);
        check_against_brute(m, true);
    }
}

TEST_CASE("features: distance_transform - point seeds equal the same seeds drawn into a mask") {
    silo::test::rng g(9);
    for (int iter = 0; iter < 50; ++iter) {
        const int w = 2 + g.below(30), h = 2 + g.below(30);
        std::vector<point2i> seeds;
        test_mask m(w, h);
        const int n = g.below(12);
        for (int k = 0; k < n; ++k) {
            const point2i p{g.below(w + 6) - 3, g.below(h + 6) - 3}; // some outside: ignored
            seeds.push_back(p);
            if (k % 3 == 0) seeds.push_back(p); // duplicates are fine
            m.set(p.x, p.y);
        }
        std::vector<float> a(static_cast<std::size_t>(w * h)), b(a.size());
        std::vector<std::int32_t> la(a.size()), lb(a.size());
        std::vector<std::byte> ws(silo::distance_transform_workspace_bytes(w, h));
        REQUIRE(silo::distance_transform(seeds, ws, silo::mutable_float_view(a.data(), w, h), silo::mutable_index_view(la.data(), w, h)) ==
                silo::dt_status::ok);
        REQUIRE(silo::distance_transform(m.view(), ws, silo::mutable_float_view(b.data(), w, h), silo::mutable_index_view(lb.data(), w, h)) ==
                silo::dt_status::ok);
        CHECK(a == b);
        CHECK(la == lb);
    }
}

TEST_CASE("features: distance_transform - no seed gives infinity everywhere and labels -1") {
    const test_mask m(13, 7);
    const dt_out o = run(m, false);
    REQUIRE(o.st == silo::dt_status::ok);
    for (std::size_t i = 0; i < o.d.size(); ++i) {
        CHECK(std::isinf(o.d[i]));
        CHECK(o.lab[i] == -1);
    }
}

TEST_CASE("features: distance_transform - strided views and skipped labels") {
    silo::test::rng g(5);
    test_mask m(17, 11, 5); // mask stride 22
    for (int k = 0; k < 6; ++k) m.set(g.below(17), g.below(11));
    const std::vector<long> ref = brute_sq(m, true);
    const int ostride = 20;
    std::vector<float> out(static_cast<std::size_t>(ostride * 11), -7.0f);
    std::vector<std::byte> ws(silo::distance_transform_workspace_bytes(17, 11) + 3);
    REQUIRE(silo::distance_transform_sq(m.view(), std::span<std::byte>(ws).subspan(3), silo::mutable_float_view(out.data(), 17, 11, ostride)) ==
            silo::dt_status::ok);
    for (int y = 0; y < 11; ++y)
        for (int x = 0; x < ostride; ++x) {
            const float v = out[static_cast<std::size_t>(y * ostride + x)];
            if (x >= 17) CHECK(v == -7.0f); // padding untouched
            else CHECK(v == static_cast<float>(ref[static_cast<std::size_t>(y * 17 + x)]));
        }
}

TEST_CASE("features: distance_transform - errors are reported and leave the output alone") {
    test_mask m(8, 6);
    m.set(2, 2);
    std::vector<float> out(48, -1.0f);
    std::vector<std::int32_t> lab(48);
    std::vector<std::byte> ws(silo::distance_transform_workspace_bytes(8, 6));
    const silo::mutable_float_view ov(out.data(), 8, 6);
    std::vector<std::byte> small(ws.size() - 1);
    CHECK(silo::distance_transform(m.view(), small, ov) == silo::dt_status::workspace_too_small);
    CHECK(silo::distance_transform(m.view(), ws, silo::mutable_float_view(out.data(), 8, 5)) == silo::dt_status::size_mismatch);
    CHECK(silo::distance_transform(m.view(), ws, ov, silo::mutable_index_view(lab.data(), 6, 8)) == silo::dt_status::size_mismatch);
    CHECK(silo::distance_transform(silo::mask_view(nullptr, 8, 6), ws, ov) == silo::dt_status::bad_view);
    CHECK(silo::distance_transform(m.view(), ws, silo::mutable_float_view(out.data(), 8, 6, 4)) == silo::dt_status::bad_view);
    CHECK(silo::distance_transform_sq(std::span<const point2i>{}, small, ov) == silo::dt_status::workspace_too_small);
    for (const float v : out) CHECK(v == -1.0f);
    // An empty image is fine and needs no workspace.
    CHECK(silo::distance_transform_workspace_bytes(0, 5) == 0);
    CHECK(silo::distance_transform(silo::mask_view{}, {}, silo::mutable_float_view{}) == silo::dt_status::ok);
    CHECK(silo::to_string(silo::dt_status::size_mismatch) == std::string_view("size_mismatch"));
}
