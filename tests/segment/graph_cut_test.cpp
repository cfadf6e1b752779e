// grid_min_cut against exhaustive search on tiny grids and against a plain
// Edmonds-Karp max-flow on medium ones; fixed seeds throughout.
#include <doctest/doctest.h>

#include "silo/segment/graph_cut.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <queue>
#include <random>
#include <vector>

namespace {

struct grid_problem {
    int w = 0, h = 0;
    std::vector<float> t, right, down;
};

grid_problem random_problem(int w, int h, std::uint32_t seed, float weight_scale, bool zeros) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> ut(-1.0f, 1.0f), uw(0.0f, weight_scale);
    std::uniform_int_distribution<int> coin(0, 5);
    grid_problem p;
    p.w = w;
    p.h = h;
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    p.t.resize(n);
    p.right.resize(n);
    p.down.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        p.t[i] = (zeros && coin(rng) == 0) ? 0.0f : ut(rng);
        p.right[i] = (zeros && coin(rng) == 0) ? 0.0f : uw(rng);
        p.down[i] = (zeros && coin(rng) == 0) ? 0.0f : uw(rng);
    }
    return p;
}

// E(L) of the header's energy; fg[i] true = foreground.
double energy(const grid_problem& p, const std::vector<bool>& fg) {
    double e = 0;
    for (int y = 0; y < p.h; ++y)
        for (int x = 0; x < p.w; ++x) {
            const std::size_t i = static_cast<std::size_t>(y * p.w + x);
            const double t = p.t[i];
            e += fg[i] ? std::max(-t, 0.0) : std::max(t, 0.0);
            if (x + 1 < p.w && fg[i] != fg[i + 1]) e += p.right[i];
            if (y + 1 < p.h && fg[i] != fg[i + static_cast<std::size_t>(p.w)]) e += p.down[i];
        }
    return e;
}

double brute_force_min(const grid_problem& p) {
    const std::size_t n = p.t.size();
    double best = std::numeric_limits<double>::infinity();
    std::vector<bool> fg(n);
    for (std::uint32_t bits = 0; bits < (1u << n); ++bits) {
        for (std::size_t i = 0; i < n; ++i) fg[i] = (bits >> i) & 1u;
        best = std::min(best, energy(p, fg));
    }
    return best;
}

// Edmonds-Karp on the explicit s-t graph: min cut value = min E (constant terms are zero here,
// since each pixel has only one nonzero terminal edge).
double edmonds_karp_min(const grid_problem& p) {
    const int n = p.w * p.h, s = n, t = n + 1, nv = n + 2;
    std::vector<std::vector<double>> cap(static_cast<std::size_t>(nv), std::vector<double>(static_cast<std::size_t>(nv), 0.0));
    auto c = [&](int a, int b) -> double& { return cap[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)]; };
    for (int y = 0; y < p.h; ++y)
        for (int x = 0; x < p.w; ++x) {
            const int i = y * p.w + x;
            const double tv = p.t[static_cast<std::size_t>(i)];
            if (tv > 0) c(s, i) += tv;
            if (tv < 0) c(i, t) += -tv;
            if (x + 1 < p.w) {
                c(i, i + 1) += p.right[static_cast<std::size_t>(i)];
                c(i + 1, i) += p.right[static_cast<std::size_t>(i)];
            }
            if (y + 1 < p.h) {
                c(i, i + p.w) += p.down[static_cast<std::size_t>(i)];
                c(i + p.w, i) += p.down[static_cast<std::size_t>(i)];
            }
        }
    double flow = 0;
    for (;;) {
        std::vector<int> prev(static_cast<std::size_t>(nv), -1);
        std::queue<int> q;
        q.push(s);
        prev[static_cast<std::size_t>(s)] = s;
        while (!q.empty() && prev[static_cast<std::size_t>(t)] < 0) {
            const int u = q.front();
            q.pop();
            for (int v = 0; v < nv; ++v)
                if (prev[static_cast<std::size_t>(v)] < 0 && c(u, v) > 1e-12) {
                    prev[static_cast<std::size_t>(v)] = u;
                    q.push(v);
                }
        }
        if (prev[static_cast<std::size_t>(t)] < 0) break;
        double b = std::numeric_limits<double>::infinity();
        for (int v = t; v != s; v = prev[static_cast<std::size_t>(v)]) b = std::min(b, c(prev[static_cast<std::size_t>(v)], v));
        for (int v = t; v != s; v = prev[static_cast<std::size_t>(v)]) {
            c(prev[static_cast<std::size_t>(v)], v) -= b;
            c(v, prev[static_cast<std::size_t>(v)]) += b;
        }
        flow += b;
    }
    return flow;
}

struct cut_run {
    silo::cut_result result;
    std::vector<bool> fg;
};

cut_run run_cut(const grid_problem& p) {
    std::vector<std::byte> mem(silo::grid_cut_workspace::required_bytes(p.w, p.h));
    silo::grid_cut_workspace ws(mem, p.w, p.h);
    std::vector<std::uint8_t> out(p.t.size(), 77);
    cut_run r;
    r.result = silo::grid_min_cut(silo::float_view(p.t.data(), p.w, p.h), silo::float_view(p.right.data(), p.w, p.h),
                                  silo::float_view(p.down.data(), p.w, p.h), ws,
                                  silo::mutable_mask_view(out.data(), p.w, p.h));
    r.fg.resize(out.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
        REQUIRE((out[i] == 0 || out[i] == 255));
        r.fg[i] = out[i] == 255;
    }
    return r;
}

} // namespace

TEST_CASE("segment: grid min cut equals brute force on tiny grids") {
    const int sizes[][2] = {{1, 1}, {2, 1}, {1, 3}, {2, 2}, {3, 3}, {4, 3}, {3, 4}, {2, 6}};
    std::uint32_t seed = 1;
    for (const auto& s : sizes)
        for (int k = 0; k < 25; ++k) {
            // Weight scales from weak to strong smoothing, with and without zero terms.
            const float scale = k % 5 == 0 ? 0.1f : (k % 5 == 1 ? 0.5f : (k % 5 == 2 ? 1.0f : (k % 5 == 3 ? 2.0f : 4.0f)));
            const grid_problem p = random_problem(s[0], s[1], seed++, scale, k % 2 == 1);
            const cut_run r = run_cut(p);
            REQUIRE(r.result.status == silo::cut_status::ok);
            CAPTURE(s[0]);
            CAPTURE(s[1]);
            CAPTURE(seed);
            CHECK(energy(p, r.fg) == doctest::Approx(brute_force_min(p)).epsilon(1e-5));
        }
}

TEST_CASE("segment: grid min cut equals Edmonds-Karp on medium grids") {
    std::uint32_t seed = 1000;
    for (const float scale : {0.2f, 0.6f, 1.5f, 3.0f})
        for (int k = 0; k < 3; ++k) {
            const grid_problem p = random_problem(12, 9, seed++, scale, k == 2);
            const cut_run r = run_cut(p);
            REQUIRE(r.result.status == silo::cut_status::ok);
            const double ek = edmonds_karp_min(p);
            CAPTURE(scale);
            CHECK(energy(p, r.fg) == doctest::Approx(ek).epsilon(1e-4));
        }
}

TEST_CASE("segment: grid min cut with on-demand weights matches the image form") {
    const grid_problem p = random_problem(40, 30, 77, 1.2f, false);
    const cut_run a = run_cut(p);
    std::vector<std::byte> mem(silo::grid_cut_workspace::required_bytes(p.w, p.h));
    silo::grid_cut_workspace ws(mem, p.w, p.h);
    std::vector<std::uint8_t> out(p.t.size());
    auto weight = [&](int x, int y, int dir) -> float {
        const std::size_t i = static_cast<std::size_t>(y * p.w + x);
        switch (dir) {
        case 0: return p.right[i];
        case 1: return p.right[i - 1];
        case 2: return p.down[i];
        default: return p.down[i - static_cast<std::size_t>(p.w)];
        }
    };
    const silo::cut_result r = silo::grid_min_cut(silo::float_view(p.t.data(), p.w, p.h), weight, ws,
                                                  silo::mutable_mask_view(out.data(), p.w, p.h));
    REQUIRE(r.status == silo::cut_status::ok);
    std::vector<bool> fg(out.size());
    for (std::size_t i = 0; i < out.size(); ++i) fg[i] = out[i] == 255;
    CHECK(energy(p, fg) == doctest::Approx(energy(p, a.fg)).epsilon(1e-5));
    // The workspace is reusable: a second run gives the same labels.
    const cut_run b = run_cut(p);
    CHECK(b.fg == a.fg);
}

TEST_CASE("segment: grid min cut fills a hole and removes a speck when smoothing is strong") {
    // 9 x 9: a foreground square with a one-pixel hole, plus an isolated speck.
    const int w = 9, h = 9;
    std::vector<float> t(81, -1.0f), right(81, 1.0f), down(81, 1.0f);
    for (int y = 2; y <= 6; ++y)
        for (int x = 2; x <= 6; ++x) t[static_cast<std::size_t>(y * w + x)] = 1.0f;
    t[4 * w + 4] = -0.5f; // hole
    t[0 * w + 8] = 0.8f;  // speck
    std::vector<std::byte> mem(silo::grid_cut_workspace::required_bytes(w, h));
    silo::grid_cut_workspace ws(mem, w, h);
    std::vector<std::uint8_t> out(81);
    const silo::cut_result r = silo::grid_min_cut(silo::float_view(t.data(), w, h), silo::float_view(right.data(), w, h),
                                                  silo::float_view(down.data(), w, h), ws,
                                                  silo::mutable_mask_view(out.data(), w, h));
    REQUIRE(r.status == silo::cut_status::ok);
    CHECK(out[4 * w + 4] == 255);
    CHECK(out[0 * w + 8] == 0);
    CHECK(out[2 * w + 2] == 255); // corners survive: 2 foreground neighbours, 2 background
    CHECK(out[1 * w + 1] == 0);
}

TEST_CASE("segment: grid min cut reports bad input") {
    std::vector<float> t(12, 0.5f), right(12, 0.1f), down(12, 0.1f);
    std::vector<std::uint8_t> out(12);
    std::vector<std::byte> mem(silo::grid_cut_workspace::required_bytes(4, 3));
    silo::grid_cut_workspace ws(mem, 4, 3);
    const silo::float_view tv(t.data(), 4, 3), rv(right.data(), 4, 3), dv(down.data(), 4, 3);
    const silo::mutable_mask_view ov(out.data(), 4, 3);
    CHECK(silo::grid_min_cut(tv, rv, dv, ws, ov).status == silo::cut_status::ok);
    CHECK(silo::grid_min_cut(silo::float_view(t.data(), 3, 3), rv, dv, ws, ov).status == silo::cut_status::size_mismatch);
    CHECK(silo::grid_min_cut(tv, rv, dv, ws, silo::mutable_mask_view(nullptr, 4, 3)).status == silo::cut_status::bad_view);
    silo::grid_cut_workspace small;
    CHECK_FALSE(small.reset(std::span<std::byte>(mem.data(), mem.size() / 2), 4, 3));
    CHECK(silo::grid_min_cut(tv, rv, dv, small, ov).status == silo::cut_status::workspace_too_small);
    silo::grid_cut_workspace fewer(mem, 2, 3); // 6 pixels: too few for 12
    CHECK(silo::grid_min_cut(tv, rv, dv, fewer, ov).status == silo::cut_status::workspace_too_small);
    silo::grid_cut_workspace other(mem, 3, 4); // 12 pixels in another shape: fine
    CHECK(silo::grid_min_cut(tv, rv, dv, other, ov).status == silo::cut_status::ok);
    right[5] = -1.0f;
    CHECK(silo::grid_min_cut(tv, rv, dv, ws, ov).status == silo::cut_status::bad_weight);
    right[5] = 0.1f;
    t[7] = std::numeric_limits<float>::quiet_NaN();
    CHECK(silo::grid_min_cut(tv, rv, dv, ws, ov).status == silo::cut_status::bad_weight);
    CHECK(silo::grid_cut_workspace::required_bytes(0, 5) == 0);
    CHECK(silo::grid_cut_workspace::required_bytes(100000, 100000) == 0);
}

TEST_CASE("segment: grid min cut on a realistic frame decides few pixels by max-flow") {
    // A 160 x 120 disc on a saturated background: only the border band is left to the max-flow.
    const int w = 160, h = 120;
    std::vector<float> t(static_cast<std::size_t>(w * h)), right(t.size(), 0.5f), down(t.size(), 0.5f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float d = std::hypot(static_cast<float>(x - 80), static_cast<float>(y - 60)) - 30.0f;
            t[static_cast<std::size_t>(y * w + x)] = std::clamp(-d / 3.0f, -1.0f, 1.0f);
        }
    std::vector<std::byte> mem(silo::grid_cut_workspace::required_bytes(w, h));
    silo::grid_cut_workspace ws(mem, w, h);
    std::vector<std::uint8_t> out(t.size());
    const silo::cut_result r = silo::grid_min_cut(silo::float_view(t.data(), w, h), silo::float_view(right.data(), w, h),
                                                  silo::float_view(down.data(), w, h), ws,
                                                  silo::mutable_mask_view(out.data(), w, h));
    REQUIRE(r.status == silo::cut_status::ok);
    CHECK(r.free_pixels < w * h / 10);
    CHECK(out[60 * w + 80] == 255);
    CHECK(out[0] == 0);
}

TEST_CASE("segment: sparse grid min cut equals the dense one, and the workspace can alternate") {
    std::mt19937 rng(4242);
    const int w = 30, h = 20;
    std::vector<std::byte> mem(silo::grid_cut_workspace::required_bytes(w, h));
    silo::grid_cut_workspace ws(mem, w, h);
    for (int k = 0; k < 12; ++k) {
        // Mostly surely-background pixels (t = -1), a few blobs of anything, strong and weak smoothing.
        grid_problem p = random_problem(w, h, 500u + static_cast<std::uint32_t>(k), k % 3 == 0 ? 2.5f : 0.8f, false);
        std::vector<std::int32_t> cand;
        for (int i = 0; i < w * h; ++i) {
            const int x = i % w, y = i / w;
            const bool blob = (x - 10) * (x - 10) + (y - 8) * (y - 8) < 30 || (x > 22 && y > 12 && k % 2 == 0);
            if (blob || rng() % 50 == 0)
                cand.push_back(i);
            else
                p.t[static_cast<std::size_t>(i)] = -1.0f;
        }
        if (k == 5) cand.push_back(cand.front()); // a duplicate is harmless
        const cut_run dense = run_cut(p);
        auto weight = [&](int x, int y, int dir) -> float {
            const std::size_t i = static_cast<std::size_t>(y * p.w + x);
            switch (dir) {
            case 0: return p.right[i];
            case 1: return p.right[i - 1];
            case 2: return p.down[i];
            default: return p.down[i - static_cast<std::size_t>(p.w)];
            }
        };
        std::vector<std::uint8_t> out(p.t.size(), 9);
        const silo::cut_result r = silo::grid_min_cut_sparse(silo::float_view(p.t.data(), w, h), cand, weight, ws,
                                                             silo::mutable_mask_view(out.data(), w, h));
        REQUIRE(r.status == silo::cut_status::ok);
        std::vector<bool> fg(out.size());
        for (std::size_t i = 0; i < out.size(); ++i) {
            REQUIRE((out[i] == 0 || out[i] == 255));
            fg[i] = out[i] == 255;
        }
        CAPTURE(k);
        CHECK(energy(p, fg) == doctest::Approx(energy(p, dense.fg)).epsilon(1e-5));
        // Every other round a dense cut in the same workspace in between: the sparse form must notice.
        if (k % 2 == 1) {
            std::vector<std::uint8_t> o2(p.t.size());
            silo::grid_min_cut(silo::float_view(p.t.data(), w, h), silo::float_view(p.right.data(), w, h),
                               silo::float_view(p.down.data(), w, h), ws, silo::mutable_mask_view(o2.data(), w, h));
        }
    }
    // No candidates at all: everything is background.
    std::vector<float> t(static_cast<std::size_t>(w * h), -1.0f);
    std::vector<std::uint8_t> out(t.size(), 7);
    auto one = [](int, int, int) { return 1.0f; };
    const silo::cut_result r = silo::grid_min_cut_sparse(silo::float_view(t.data(), w, h), std::span<const std::int32_t>(),
                                                         one, ws, silo::mutable_mask_view(out.data(), w, h));
    CHECK(r.status == silo::cut_status::ok);
    CHECK(r.x1 < r.x0);
    for (const auto v : out) CHECK(v == 0);
}
