// silo/library/restricted_lookup.hpp - lookup near the previous frame's hits
// (paper §2.2, Fig. 5: pool A restricted, pool B unrestricted).
//
// What: `restricted_lookup` remembers the views the last frame returned.  A new
//   frame scans pool A only: for every remembered view (pose p, azimuth a), the
//   views of p and of p's neighbours (the library's NBRS table) at azimuths
//   a - s .. a + s of the same elevation ring (s = azimuth_steps).  The views
//   remembered are the scanned pool's best `seed_hits` (default 200), more than
//   the k returned: seeding from the top 50 alone lets a region of look-alikes
//   that drops out of one frame's top 50 never come back (measured on the
//   held-out walk: recall of the linear top 50 0.88 -> 0.92 at K 64, 100 mm).  Pool B, the
//   whole library, runs instead when there is nothing to start from (first
//   frame, after lose_track()), every `full_scan_every` frames, and in
//   addition to pool A when pool A's best forward chamfer is worse than
//   `poor_match_ratio` x the running mean of the frames' best (the person
//   moved faster than the table reaches, or the track was wrong).
//   Pool A is collected with a bitmap over the views (duplicates meet there)
//   and scanned as ascending runs of views, so a pool that covers the library
//   gives exactly lookup_scan's hits.  Ranks are fused within the scanned pool.
// Input -> output: observed_silhouette -> up to k lookup_hit, best first, and a
//   restricted_lookup_report (views examined, which pools ran).
// Memory: restricted_lookup_storage_bytes(...) caller bytes, carved at init();
//   search() allocates nothing.  Cost: pool A is O(hits x (1 + K) x (2s + 1))
//   views plus a sort of the touched poses; it does not grow with the library.
// Errors: init() returns false when the storage is too small or the library empty.
#pragma once

#include "silo/base/storage_carver.hpp"
#include "silo/library/lookup.hpp"
#include "silo/library/pose_library.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>

namespace silo {

struct restricted_lookup_options {
    bool enabled = false;               ///< off: every frame scans the whole library (lookup_scan)
    std::uint32_t full_scan_every = 0;  ///< pool B every N frames (0: only to start, recover or after lose_track())
    float poor_match_ratio = 1.5f;      ///< pool B too when pool A's best chamfer > this x its running mean (0: never)
    std::uint32_t azimuth_steps = 1;    ///< pool A azimuths: each remembered view's +- this many steps
    std::uint32_t seed_hits = 200;      ///< views remembered as the next frame's seeds (the pool's best; at least the k returned)
};

struct restricted_lookup_report {
    std::uint32_t examined = 0;    ///< views scored this frame (pool A + pool B)
    std::uint32_t pool_a_views = 0; ///< views in pool A (0 when it did not run)
    bool full_scan = false;        ///< pool B ran
    bool recovered = false;        ///< pool B ran because pool A's best match was poor
};

/// Caller bytes for a library of `views` views, up to `max_hits` remembered hits and a neighbour
/// table of `max_neighbours` slots per pose (disabled: only the remembered hits).
constexpr std::size_t restricted_lookup_seed_count(std::size_t max_hits, const restricted_lookup_options& o) noexcept {
    return o.enabled ? std::max<std::size_t>(max_hits, o.seed_hits) : max_hits;
}

constexpr std::size_t restricted_lookup_storage_bytes(std::size_t views, std::size_t max_hits, std::size_t max_neighbours,
                                                      const restricted_lookup_options& o) noexcept {
    const std::size_t seeds = restricted_lookup_seed_count(max_hits, o);
    const std::size_t all_views = views;
    if (!o.enabled) views = max_neighbours = 0;
    const std::size_t azimuth_steps = o.enabled ? o.azimuth_steps : 0;
    const std::size_t poses = seeds * (1 + max_neighbours);
    // Ranges are runs of distinct views: never more than the views themselves.
    const std::size_t ranges = o.enabled ? std::min(poses * (2 * azimuth_steps + 1), all_views) : seeds;
    return 5 * 64 + seeds * sizeof(std::uint32_t) + (o.enabled ? seeds * sizeof(lookup_hit) : 0) + (views + 63) / 64 * sizeof(std::uint64_t) +
           poses * sizeof(std::uint32_t) + ranges * sizeof(view_range);
}

class restricted_lookup {
public:
    /// @param[in] max_hits  most hits a search returns (and remembers)
    bool init(const pose_library_view& lib, std::size_t max_hits, std::span<std::byte> storage,
              const restricted_lookup_options& o) noexcept {
        if (lib.empty() || lib.views().empty() || max_hits == 0) return false;
        const std::size_t k = o.enabled ? lib.neighbours().max_neighbours() : 0;
        if (storage.size() < restricted_lookup_storage_bytes(lib.views().size(), max_hits, k, o)) return false;
        lib_ = lib;
        opt_ = o;
        max_hits_ = max_hits;
        seeds_cap_ = restricted_lookup_seed_count(max_hits, o);
        vpp_ = lib.views_per_pose();
        // Azimuth ring: the leading directions at direction 0's elevation (the builder writes
        // elevation-major rings); anything else is treated as one ring.
        const auto dirs = lib.directions();
        ring_ = 1;
        while (ring_ < dirs.size() && dirs[ring_].elevation == dirs[0].elevation) ++ring_;
        if (vpp_ % ring_ != 0) ring_ = vpp_;
        storage_carver carve(storage);
        auto take = [&](std::size_t bytes) { return carve.take(bytes); };
        prev_ = reinterpret_cast<std::uint32_t*>(take(seeds_cap_ * sizeof(std::uint32_t)));
        seed_hits_ = o.enabled ? std::span<lookup_hit>(reinterpret_cast<lookup_hit*>(take(seeds_cap_ * sizeof(lookup_hit))), seeds_cap_)
                               : std::span<lookup_hit>{};
        mark_words_ = o.enabled ? (lib.views().size() + 63) / 64 : 0;
        marks_ = reinterpret_cast<std::uint64_t*>(take(mark_words_ * sizeof(std::uint64_t)));
        std::fill(marks_, marks_ + mark_words_, std::uint64_t{0});
        touched_cap_ = seeds_cap_ * (1 + k);
        touched_ = reinterpret_cast<std::uint32_t*>(take(touched_cap_ * sizeof(std::uint32_t)));
        ranges_cap_ = o.enabled ? std::min(touched_cap_ * (2 * std::size_t(o.azimuth_steps) + 1), lib.views().size()) : touched_cap_;
        ranges_ = reinterpret_cast<view_range*>(take(ranges_cap_ * sizeof(view_range)));
        prev_n_ = 0;
        since_full_ = 0;
        mean_best_ = 0;
        return true;
    }

    /// Forget the remembered hits: the next search scans the whole library (after a skipped frame).
    void lose_track() noexcept { prev_n_ = 0; }

    /// Pool A of a set of seed views, as ascending view ranges (valid until the next call).
    /// Needs init() with options.enabled.
    std::span<const view_range> pool_of(std::span<const std::uint32_t> seeds) noexcept {
        if (!opt_.enabled) return {};
        const auto& nb = lib_.neighbours();
        const std::size_t views = lib_.views().size();
        const std::size_t reach = std::min<std::size_t>(2 * std::size_t(opt_.azimuth_steps) + 1, ring_);
        std::size_t nt = 0;
        for (const std::uint32_t v : seeds) {
            if (v >= views) continue;
            const std::uint32_t p = lib_.pose_of_view(v);
            const std::size_t d = v % vpp_, ring0 = d - d % ring_, a = d % ring_;
            auto mark = [&](std::uint32_t q) {
                if (nt == touched_cap_) return;
                touched_[nt++] = q;
                const std::size_t base = std::size_t(q) * vpp_ + ring0;
                // a - s .. a + s around the ring (reach <= ring_, so no azimuth twice).
                for (std::size_t t = 0; t < reach; ++t) {
                    const std::size_t az = (a + ring_ * (opt_.azimuth_steps + 1) + t - opt_.azimuth_steps) % ring_;
                    const std::size_t view = base + az;
                    marks_[view / 64] |= std::uint64_t{1} << (view % 64);
                }
            };
            mark(p);
            if (!nb.empty())
                for (const std::uint32_t q : nb.of(p)) mark(q);
        }
        std::sort(touched_, touched_ + nt);
        nt = static_cast<std::size_t>(std::unique(touched_, touched_ + nt) - touched_);
        std::size_t nr = 0;
        pool_views_ = 0;
        for (std::size_t i = 0; i < nt; ++i) {
            const std::size_t base = std::size_t(touched_[i]) * vpp_;
            for (std::size_t d = 0; d < vpp_; ++d) {
                const std::size_t view = base + d;
                std::uint64_t& w = marks_[view / 64];
                const std::uint64_t bit = std::uint64_t{1} << (view % 64);
                if (!(w & bit)) continue;
                w &= ~bit;
                ++pool_views_;
                if (nr && ranges_[nr - 1].first + ranges_[nr - 1].count == view) ++ranges_[nr - 1].count;
                else if (nr < ranges_cap_) ranges_[nr++] = {static_cast<std::uint32_t>(view), 1};
            }
        }
        return {ranges_, nr};
    }

    /// Look up one frame.  @param[in] workspace lookup_workspace_bytes(library views, lo)
    /// @param[out] out  at least options.hits entries.  @return hits written
    std::size_t search(const observed_silhouette& obs, std::span<std::byte> workspace, std::span<lookup_hit> out,
                       const lookup_options& lo, restricted_lookup_report* report = nullptr) noexcept {
        restricted_lookup_report r;
        const auto views = lib_.views();
        // Enabled: scan into the seed buffer (the pool's best seed_hits), return its first lo.hits.
        const std::size_t k = std::min({lo.hits, out.size(), max_hits_});
        lookup_options so = lo;
        std::span<lookup_hit> dst = out;
        if (opt_.enabled) {
            so.hits = seeds_cap_;
            so.min_hits = std::max(lo.min_hits, seeds_cap_);
            dst = seed_hits_;
        }
        std::size_t n = 0;
        bool full = !opt_.enabled || prev_n_ == 0 || (opt_.full_scan_every && since_full_ + 1 >= opt_.full_scan_every);
        if (!full) {
            const std::span<const view_range> pool = pool_of({prev_, prev_n_});
            r.pool_a_views = static_cast<std::uint32_t>(pool_views_);
            r.examined = r.pool_a_views;
            n = lookup_scan(obs, views, pool, workspace, dst, so);
            const float best = best_chamfer(dst.first(std::min(n, k)));
            if (n == 0 || (opt_.poor_match_ratio > 0 && mean_best_ > 0 && best > opt_.poor_match_ratio * mean_best_)) {
                full = true;
                r.recovered = true;
            }
        }
        if (full) {
            n = lookup_scan(obs, views, workspace, dst, so);
            r.examined += static_cast<std::uint32_t>(views.size());
            r.full_scan = true;
            since_full_ = 0;
        } else {
            ++since_full_;
        }
        // Remember the best seed_hits as the next frame's seeds, and track the typical best match.
        prev_n_ = std::min(n, seeds_cap_);
        for (std::size_t i = 0; i < prev_n_; ++i) prev_[i] = dst[i].view;
        if (opt_.enabled) {
            // The k returned: rank order within the scanned pool, as a lookup of k hits would give
            // (lo's rank-fraction cut applies beyond min_hits).
            std::size_t m = 0;
            const std::size_t kmin = std::min(lo.min_hits, k);
            for (std::size_t i = 0; i < n && m < k; ++i) {
                if (m >= kmin && lo.max_rank_fraction < 1.0 &&
                    double(dst[i].rank_sum) > lo.max_rank_fraction * 2.0 * double(r.full_scan ? views.size() : r.pool_a_views))
                    break;
                out[m++] = dst[i];
            }
            n = m;
        }
        if (n) {
            const float best = best_chamfer(out.first(n));
            mean_best_ = mean_best_ > 0 ? 0.9f * mean_best_ + 0.1f * best : best;
        }
        if (report) *report = r;
        return n;
    }

    std::size_t azimuths_per_ring() const noexcept { return ring_; }
    std::size_t last_pool_views() const noexcept { return pool_views_; }

private:
    static float best_chamfer(std::span<const lookup_hit> hits) noexcept {
        float b = 1e30f;
        for (const lookup_hit& h : hits) b = std::min(b, static_cast<float>(h.chamfer));
        return b;
    }

    pose_library_view lib_{};
    restricted_lookup_options opt_{};
    std::size_t max_hits_ = 0, seeds_cap_ = 0, vpp_ = 1, ring_ = 1;
    std::span<lookup_hit> seed_hits_{};
    std::uint32_t* prev_ = nullptr;
    std::size_t prev_n_ = 0;
    std::uint64_t* marks_ = nullptr;
    std::size_t mark_words_ = 0;
    std::uint32_t* touched_ = nullptr;
    std::size_t touched_cap_ = 0;
    view_range* ranges_ = nullptr;
    std::size_t ranges_cap_ = 0, pool_views_ = 0;
    std::uint32_t since_full_ = 0;
    float mean_best_ = 0;
};

} // namespace silo
