// Viterbi: exact against brute force, skipped frames, incremental commits.
#include "support.hpp"

#include "silo/track/viterbi.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

struct problem {
    std::vector<std::vector<float>> unary;                // per frame (empty = skipped)
    std::vector<std::vector<std::vector<float>>> trans;   // per frame: [prev][cur] from the previous real frame
};

problem random_problem(std::mt19937& rng, int frames, int max_k, double skip_p) {
    std::uniform_real_distribution<float> u(0.f, 10.f);
    problem p;
    int prev_k = 0;
    for (int f = 0; f < frames; ++f) {
        const bool skip = f > 0 && f + 1 < frames && std::uniform_real_distribution<double>(0, 1)(rng) < skip_p;
        if (skip) {
            p.unary.emplace_back();
            p.trans.emplace_back();
            continue;
        }
        const int k = 1 + int(rng() % unsigned(max_k));
        std::vector<float> un(k);
        for (auto& v : un) v = u(rng);
        std::vector<std::vector<float>> tr(prev_k, std::vector<float>(k));
        for (auto& r : tr)
            for (auto& v : r) v = u(rng);
        p.unary.push_back(un);
        p.trans.push_back(tr);
        prev_k = k;
    }
    return p;
}

// Exhaustive minimum over all paths.
float brute_force(const problem& p, std::vector<int>& best_path) {
    const int frames = int(p.unary.size());
    std::vector<int> path(frames, -1);
    float best = std::numeric_limits<float>::infinity();
    auto rec = [&](auto&& self, int f, int prev_real_state, float cost) -> void {
        if (f == frames) {
            if (cost < best) {
                best = cost;
                best_path = path;
            }
            return;
        }
        if (p.unary[f].empty()) {
            path[f] = -1;
            self(self, f + 1, prev_real_state, cost);
            return;
        }
        for (int j = 0; j < int(p.unary[f].size()); ++j) {
            float c = cost + p.unary[f][j];
            if (prev_real_state >= 0) c += p.trans[f][prev_real_state][j];
            path[f] = j;
            self(self, f + 1, j, c);
        }
    };
    rec(rec, 0, -1, 0.f);
    return best;
}

float path_cost(const problem& p, const std::vector<std::int32_t>& path) {
    float c = 0;
    int prev = -1;
    for (std::size_t f = 0; f < path.size(); ++f) {
        if (path[f] < 0) continue;
        c += p.unary[f][path[f]];
        if (prev >= 0) c += p.trans[f][prev][path[f]];
        prev = path[f];
    }
    return c;
}

template <std::size_t K>
silo::viterbi_status push_frame(silo::viterbi<K>& v, const problem& p, std::size_t f, std::vector<std::size_t>* gaps = nullptr) {
    if (p.unary[f].empty()) return v.push_skip();
    return v.push(std::span<const float>(p.unary[f]), [&](std::size_t i, std::size_t j, std::size_t gap) {
        if (gaps) gaps->push_back(gap);
        return p.trans[f][i][j];
    });
}

} // namespace

TEST_CASE("viterbi: batch decode finds the brute-force optimum") {
    std::mt19937 rng(2024);
    for (int trial = 0; trial < 200; ++trial) {
        const problem p = random_problem(rng, 1 + trial % 7, 4, trial % 3 == 0 ? 0.3 : 0.0);
        std::vector<silo::viterbi<4>::frame_record> store(8);
        silo::viterbi<4> v(store);
        for (std::size_t f = 0; f < p.unary.size(); ++f) REQUIRE(push_frame(v, p, f) == silo::viterbi_status::ok);
        std::vector<std::int32_t> path(p.unary.size());
        REQUIRE(v.decode(path) == p.unary.size());
        std::vector<int> bf_path;
        const float bf = brute_force(p, bf_path);
        CHECK(path_cost(p, path) == doctest::Approx(bf).epsilon(1e-5));
        CHECK(v.best_cost() == doctest::Approx(bf).epsilon(1e-5));
        for (std::size_t f = 0; f < p.unary.size(); ++f)
            if (p.unary[f].empty()) CHECK(path[f] == silo::viterbi_skipped);
    }
}

TEST_CASE("viterbi: skipped frames connect the neighbours and report the gap") {
    problem p;
    p.unary = {{0.f, 5.f}, {}, {}, {1.f, 0.f}};
    p.trans = {{}, {}, {}, {{0.f, 9.f}, {0.f, 0.f}}};
    std::vector<silo::viterbi<2>::frame_record> store(4);
    silo::viterbi<2> v(store);
    std::vector<std::size_t> gaps;
    for (std::size_t f = 0; f < 4; ++f) REQUIRE(push_frame(v, p, f, &gaps) == silo::viterbi_status::ok);
    REQUIRE_FALSE(gaps.empty());
    for (auto g : gaps) CHECK(g == 3);
    std::vector<std::int32_t> path(4);
    REQUIRE(v.decode(path) == 4);
    CHECK(path[0] == 0);
    CHECK(path[1] == silo::viterbi_skipped);
    CHECK(path[2] == silo::viterbi_skipped);
    CHECK(path[3] == 0); // 0 + 1 + 0 beats 0 + 0 + 9 and 5 + ...
}

TEST_CASE("viterbi: incremental commits never change and match batch with a long delay") {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 50; ++trial) {
        const int frames = 40;
        const problem p = random_problem(rng, frames, 5, 0.1);
        // Batch result.
        std::vector<silo::viterbi<5>::frame_record> big(frames);
        silo::viterbi<5> batch(big);
        for (std::size_t f = 0; f < p.unary.size(); ++f) REQUIRE(push_frame(batch, p, f) == silo::viterbi_status::ok);
        std::vector<std::int32_t> batch_path(frames);
        REQUIRE(batch.decode(batch_path) == std::size_t(frames));

        for (std::size_t delay : {std::size_t(3), std::size_t(12)}) {
            std::vector<silo::viterbi<5>::frame_record> ring(delay + 1);
            silo::viterbi<5> online(ring);
            std::vector<std::int32_t> committed;
            std::vector<std::int32_t> buf(frames);
            for (std::size_t f = 0; f < p.unary.size(); ++f) {
                REQUIRE(push_frame(online, p, f) == silo::viterbi_status::ok);
                const std::size_t n = online.commit(delay, buf);
                committed.insert(committed.end(), buf.begin(), buf.begin() + long(n));
                CHECK(committed.size() == online.committed_frames());
            }
            // Flush: decode the pending tail and append it.
            const std::size_t pending = online.frames() - online.committed_frames();
            REQUIRE(online.decode(buf) == pending);
            committed.insert(committed.end(), buf.begin(), buf.begin() + long(pending));
            REQUIRE(committed.size() == std::size_t(frames));
            // A consistent path whose cost is never below the optimum, and equal to it when the
            // delay is long enough for the choices to have settled (the paper: ~10 frames).
            const float c_online = path_cost(p, committed), c_batch = path_cost(p, batch_path);
            CHECK(c_online >= c_batch - 1e-3f);
            if (delay == 12) CHECK(c_online == doctest::Approx(c_batch).epsilon(1e-5));
        }
    }
}

TEST_CASE("viterbi: capacity and candidate limits are reported, not overrun") {
    std::vector<silo::viterbi<3>::frame_record> store(2);
    silo::viterbi<3> v(store);
    const float four[4] = {1, 2, 3, 4};
    auto zero = [](std::size_t, std::size_t, std::size_t) { return 0.f; };
    // Results are taken outside CHECK(): GCC 12 reports a false -Wmaybe-uninitialized through
    // doctest's expression decomposition otherwise.
    const auto s_many = v.push(std::span<const float>(four, 4), zero);
    const auto s_none = v.push(std::span<const float>(four, 0), zero);
    const auto s_1 = v.push(std::span<const float>(four, 3), zero);
    const auto s_2 = v.push(std::span<const float>(four, 3), zero);
    const auto s_full = v.push(std::span<const float>(four, 3), zero);
    CHECK(s_many == silo::viterbi_status::too_many_candidates);
    CHECK(s_none == silo::viterbi_status::no_candidates);
    CHECK(s_1 == silo::viterbi_status::ok);
    CHECK(s_2 == silo::viterbi_status::ok);
    CHECK(s_full == silo::viterbi_status::capacity_exceeded);
    std::vector<std::int32_t> out(1);
    const std::size_t decoded = v.decode(out);
    CHECK(decoded == 0); // too short
    std::vector<std::int32_t> fixed(2);
    const std::size_t n_committed = v.commit(1, fixed);
    CHECK(n_committed == 1);
    const auto s_again = v.push(std::span<const float>(four, 3), zero);
    CHECK(s_again == silo::viterbi_status::ok); // room again
}
