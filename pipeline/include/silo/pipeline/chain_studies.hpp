// silo/pipeline/chain_studies.hpp - research studies of the first-order chain (paper §3.4):
//
//   convergence (Fig. 13): the chain decoded many times, each with its first
//     frame forced to a random library pose (placed on the first frame's
//     box); per frame, how many distinct candidates those runs choose.  The
//     paper saw two distinct solutions after about 10 frames, one after 45.
//   end effects (Fig. 14): the chain decoded on every prefix of the clip;
//     per prefix, how far back from its end its solution differs from the
//     whole clip's.  The paper saw at most the last 8-10 frames change, the
//     ground for committing online results after a delay.
//
// Both work on tables taken once from the tracker: per frame the candidates'
// zeta and motion states; transitions are lambda * Delta(1) / gap, as the
// tracker's chain.  Skipped frames have no candidates and are bridged.
// Research code: allocation is fine here (it runs after tracking).
#pragma once

#include "silo/library/pose_library.hpp"
#include "silo/track/track_candidate.hpp"
#include "silo/track/viterbi.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <vector>

namespace silo::pipeline {

struct chain_tables {
    std::vector<std::vector<float>> unary;                 ///< per frame, per candidate (empty: skipped)
    std::vector<std::vector<part_motion_state>> states;    ///< per frame, per candidate
    std::vector<silhouette_frame> boxes;                   ///< observed box per frame
    std::vector<std::vector<float>> transition;            ///< per frame: lambda Delta / gap from the previous real frame, i * n + j
    float lambda = 1;
    motion_weights weights{};
    /// Candidates come in pairs 2i, 2i + 1 (a hit and its kinetic jump, as the tracker makes them).
    /// A parallel view cannot tell a whole path from its jump - the same silhouettes and the same
    /// Delta, so the same energy - and the studies count the two as one solution.
    bool jump_pairs = true;
};

/// The kinetic jump of candidate c (itself without pairs).
inline std::int32_t jump_of(const chain_tables& t, std::int32_t c) noexcept { return t.jump_pairs && c >= 0 ? c ^ 1 : c; }

/// Fill `transition` from `unary` and `states` (once; every decode then only adds).
inline void compute_transitions(chain_tables& t) {
    const std::size_t n = t.unary.size();
    t.transition.assign(n, {});
    std::size_t prev = n;
    for (std::size_t f = 0; f < n; ++f) {
        const std::size_t k = t.unary[f].size();
        if (k == 0) continue;
        if (prev != n) {
            const std::size_t kp = t.unary[prev].size();
            const float gap = static_cast<float>(f - prev);
            t.transition[f].resize(kp * k);
            for (std::size_t i = 0; i < kp; ++i)
                for (std::size_t j = 0; j < k; ++j)
                    t.transition[f][i * k + j] = t.lambda * motion_difference(t.states[prev][i], t.states[f][j], t.weights) / gap;
        }
        prev = f;
    }
}

/// Best first-order path over frames [0, length) (viterbi_skipped where there are no candidates).
/// @param[in] forced  if non-null: frame `forced_frame` may only take this state (a pose of its own)
inline std::vector<std::int32_t> decode_prefix(const chain_tables& t, std::size_t length,
                                               const part_motion_state* forced = nullptr, std::size_t forced_frame = 0) {
    constexpr float inf = std::numeric_limits<float>::infinity();
    std::vector<std::int32_t> path(length, viterbi_skipped);
    std::vector<std::vector<std::int32_t>> back(length);
    std::vector<float> cost, next;
    const part_motion_state* prev_states = nullptr;
    std::size_t prev_n = 0, prev_f = 0;
    bool started = false;
    part_motion_state forced_state{};
    for (std::size_t f = 0; f < length; ++f) {
        const bool is_forced = forced && f == forced_frame;
        const std::size_t n = is_forced ? 1 : t.unary[f].size();
        if (n == 0) continue;
        const part_motion_state* st = is_forced ? &forced_state : t.states[f].data();
        if (is_forced) forced_state = *forced;
        next.assign(n, inf);
        back[f].assign(n, -1);
        for (std::size_t j = 0; j < n; ++j) {
            const float u = is_forced ? 0.0f : t.unary[f][j];
            if (!started) {
                next[j] = u;
                continue;
            }
            const float gap = static_cast<float>(f - prev_f);
            const bool from_forced = forced && prev_f == forced_frame;
            for (std::size_t i = 0; i < prev_n; ++i) {
                const float d = from_forced ? t.lambda * motion_difference(prev_states[i], st[j], t.weights) / gap
                                            : t.transition[f][i * n + j];
                const float c = cost[i] + d;
                if (c < next[j]) {
                    next[j] = c;
                    back[f][j] = static_cast<std::int32_t>(i);
                }
            }
            next[j] += u;
        }
        cost.swap(next);
        prev_states = is_forced ? &forced_state : st;
        prev_n = n;
        prev_f = f;
        started = true;
    }
    if (!started) return path;
    std::int32_t s = 0;
    for (std::size_t i = 1; i < prev_n; ++i)
        if (cost[i] < cost[std::size_t(s)]) s = std::int32_t(i);
    for (std::size_t f = prev_f + 1; f-- > 0;) {
        if (back[f].empty()) continue;
        path[f] = s;
        s = back[f][std::size_t(s)];
        if (s < 0) break;
    }
    return path;
}

struct convergence_study {
    std::size_t runs = 0;
    std::vector<std::size_t> distinct;   ///< per frame: distinct candidates chosen over the runs
    std::vector<std::size_t> distinct_paths; ///< per frame: distinct solutions from that frame on, a path and its jump counted once
    std::vector<double> agree;           ///< per frame: fraction of runs choosing the free chain's candidate
};

/// Fig. 13: `runs` decodes with frame `first` (the first real frame) forced to a random library view.
inline convergence_study study_convergence(const chain_tables& t, const pose_library_view& lib, const body_dimensions& dims,
                                           std::size_t runs, std::uint64_t seed) {
    convergence_study out;
    const std::size_t n = t.unary.size();
    std::size_t first = 0;
    while (first < n && t.unary[first].empty()) ++first;
    out.runs = runs;
    out.distinct.assign(n, 0);
    out.agree.assign(n, 0.0);
    if (first == n) return out;
    const std::vector<std::int32_t> free_path = decode_prefix(t, n);
    std::vector<std::set<std::int32_t>> chosen(n);
    std::vector<std::vector<std::int32_t>> paths;
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<std::uint32_t> pick(0, std::uint32_t(lib.views().size() - 1));
    for (std::size_t r = 0; r < runs; ++r) {
        const track_candidate c = place_view(lib, pick(rng), t.boxes[first]);
        part_motion_state st;
        compute_motion_state(dims, candidate_pose(lib, c), st, t.weights);
        const std::vector<std::int32_t> p = decode_prefix(t, n, &st, first);
        for (std::size_t f = first + 1; f < n; ++f) {
            if (p[f] == viterbi_skipped) continue;
            chosen[f].insert(p[f]);
            out.agree[f] += p[f] == free_path[f] || p[f] == jump_of(t, free_path[f]) ? 1.0 / double(runs) : 0.0;
        }
        paths.push_back(p);
    }
    for (std::size_t f = 0; f < n; ++f) out.distinct[f] = chosen[f].size();
    // Distinct tails: from frame f on, runs whose paths agree up to one global jump are one solution.
    out.distinct_paths.assign(n, 0);
    for (std::size_t f = first + 1; f < n; ++f) {
        std::set<std::vector<std::int32_t>> tails;
        for (const auto& p : paths) {
            std::vector<std::int32_t> a(p.begin() + std::ptrdiff_t(f), p.end()), b = a;
            for (auto& v : b) v = jump_of(t, v);
            tails.insert(std::min(a, b));
        }
        out.distinct_paths[f] = tails.size();
    }
    return out;
}

struct prefix_study {
    std::vector<std::size_t> length;  ///< prefix lengths
    std::vector<std::size_t> changed; ///< frames of the prefix whose choice differs from the whole clip's
    std::vector<std::size_t> reach;   ///< prefix length minus the first differing frame (0: none differs)
};

/// Fig. 14: every prefix decoded alone and compared with the whole clip's solution.
inline prefix_study study_prefixes(const chain_tables& t) {
    prefix_study out;
    const std::size_t n = t.unary.size();
    const std::vector<std::int32_t> full = decode_prefix(t, n);
    for (std::size_t len = 1; len <= n; ++len) {
        const std::vector<std::int32_t> p = decode_prefix(t, len);
        // Against the whole clip's solution or its jump, whichever the prefix follows (a tie).
        std::size_t best_changed = len + 1, best_reach = 0;
        for (const bool jumped : {false, true}) {
            std::size_t changed = 0, first_diff = len;
            for (std::size_t f = 0; f < len; ++f)
                if (p[f] != (jumped ? jump_of(t, full[f]) : full[f])) {
                    ++changed;
                    first_diff = std::min(first_diff, f);
                }
            if (changed < best_changed) {
                best_changed = changed;
                best_reach = len - first_diff;
            }
        }
        out.length.push_back(len);
        out.changed.push_back(best_changed);
        out.reach.push_back(best_reach);
    }
    return out;
}

} // namespace silo::pipeline
