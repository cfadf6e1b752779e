// silo/library/lookup.hpp - find the library views whose silhouettes look most
// like an observed one (paper §2.2, "Lookup").
//
// What: two measures over the stored 248-byte descriptors, fused by rank:
//   * turning-angle distance: L1 between the observed and the stored turning
//     traces (both start at the topmost point and run clockwise; not rotation
//     invariant, on purpose: gravity is informative);
//   * one-way chamfer (Eq. 1) from the library border into the observed border:
//     the observed border's distance transform is built once per frame on a
//     256 x 256 grid in the descriptor's normalised units (1/200 of the
//     silhouette height, centred on its bounding box), so each view costs 56
//     byte lookups with no per-view scaling;
//   * the hits are the k views with the smallest sum of the two ranks (ranks by
//     counting - the scores are small integers - so the scan is O(n), no sort).
//   The scan runs over the whole library or over a list of view ranges (the
//   restricted search of Fig. 5: the views of poses near the last frame's).
// Input -> output: a mask -> observed_silhouette (once per frame); then
//   observed_silhouette + views -> up to k lookup_hit, best first.
// Memory: caller workspaces (observe_workspace_bytes, lookup_workspace_bytes);
//   nothing is allocated.  Complexity: O(n) over n scanned views.
// Errors: describe_status from observe_silhouette; lookup_scan returns 0 hits
//   when the workspace is too small or nothing was scanned.
#pragma once

#include "silo/base/image_view.hpp"
#include "silo/base/point.hpp"
#include "silo/base/rounding.hpp"
#include "silo/contour/resample_contour.hpp"
#include "silo/features/distance_transform.hpp"
#include "silo/features/silhouette_descriptor.hpp"
#include "silo/library/scan_kernels.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>

namespace silo {

/// What lookup and the chain need of one observed frame.
struct observed_silhouette {
    silhouette_descriptor descriptor{};                 ///< same layout as a stored view
    silhouette_frame frame{};                           ///< bounding box in pixels
    point2f border[descriptor_border_points]{};         ///< the 56 border points, normalised units (1/200 height), unquantised
    alignas(64) std::uint8_t grid[chamfer_grid_bytes]{}; ///< distance to the observed border, normalised units, clamped at 255
};

/// Largest turning SAD (128 * 255) and chamfer sum (56 * 255): the histogram sizes.
inline constexpr std::size_t lookup_turning_levels = descriptor_turning_samples * 255 + 1;
inline constexpr std::size_t lookup_chamfer_levels = descriptor_border_points * 255 + 1;

/// Workspace of the chamfer grid's distance transform (chamfer_grid_distances): one row of the
/// lower envelope and the column scan, about 7 KB.
inline constexpr std::size_t chamfer_grid_workspace_bytes =
    64 + chamfer_grid_side * (2 * sizeof(double) + 2 * sizeof(std::int32_t)) + sizeof(double) + chamfer_grid_side;

/// Workspace for observe_silhouette on a w x h mask.
constexpr std::size_t observe_workspace_bytes(int w, int h) noexcept {
    return describe_workspace_bytes(w, h) + 64 + chamfer_grid_workspace_bytes;
}

namespace detail {
inline std::byte* align_up(std::byte* p, std::size_t a) noexcept {
    const auto m = reinterpret_cast<std::uintptr_t>(p) % a;
    return m ? p + (a - m) : p;
}
} // namespace detail

/// The chamfer grid's distances in place: `grid` (chamfer_grid_side^2 bytes) holds nonzero at the
/// border's cells on entry and, on exit, the Euclidean distance to the nearest of them rounded to
/// the nearest integer and clamped at 255 (255 everywhere when there is none).  The same
/// arithmetic as distance_transform() (Felzenszwalb-Huttenlocher: squared column distances, then
/// the lower envelope of parabolas per row, in double) followed by the float sqrt and rounding, so
/// the bytes equal that path's; but the column pass keeps its distances in the grid itself (a
/// column distance is below 256) and the row pass one row at a time, so it needs no 256 KB float
/// image and no 64 KB seed mask.  @param[in] workspace  chamfer_grid_workspace_bytes
/// @return false when the workspace is too small
inline bool chamfer_grid_distances(std::uint8_t* grid, std::span<std::byte> workspace) noexcept {
    if (workspace.size() < chamfer_grid_workspace_bytes) return false;
    constexpr int side = static_cast<int>(chamfer_grid_side);
    std::byte* p = detail::align_up(workspace.data(), 64);
    double* f = reinterpret_cast<double*>(p);            // side: one row of squared column distances
    double* z = f + side;                                // side + 1: envelope breakpoints
    std::int32_t* v = reinterpret_cast<std::int32_t*>(z + side + 1); // side: envelope apexes
    std::int32_t* col = v + side;                        // side: last seed row per column
    auto* seeded = reinterpret_cast<std::uint8_t*>(col + side); // side: the column has a seed
    // Columns: distance to the nearest seed above, then the nearer of that and the one below.
    // Every distance is below 256 and fits the grid's byte; in the first pass 255 also stands for
    // "no seed above yet", which the second pass replaces in any column that has a seed at all (a
    // column without one stays infinite: `seeded` says which).  Seeds become 0, all else >= 1.
    for (int x = 0; x < side; ++x) {
        col[x] = -1;
        seeded[x] = 0;
    }
    for (int y = 0; y < side; ++y) {
        std::uint8_t* row = grid + static_cast<std::size_t>(y) * chamfer_grid_side;
        for (int x = 0; x < side; ++x) {
            if (row[x] != 0) {
                col[x] = y;
                seeded[x] = 1;
                row[x] = 0;
            } else {
                row[x] = col[x] >= 0 ? static_cast<std::uint8_t>(y - col[x]) : std::uint8_t(255);
            }
        }
    }
    for (int x = 0; x < side; ++x) col[x] = -1;
    for (int y = side - 1; y >= 0; --y) {
        std::uint8_t* row = grid + static_cast<std::size_t>(y) * chamfer_grid_side;
        for (int x = 0; x < side; ++x) {
            if (row[x] == 0) col[x] = y;
            else if (col[x] >= 0 && col[x] - y < row[x]) row[x] = static_cast<std::uint8_t>(col[x] - y);
        }
    }
    // Rows: D(x) = min over x' of (x - x')^2 + f(x'), the lower envelope of parabolas, exactly as
    // detail::edt_passes; then sqrt in float and rounding, as observe_silhouette always did.
    constexpr double dinf = std::numeric_limits<double>::infinity();
    for (int y = 0; y < side; ++y) {
        std::uint8_t* row = grid + static_cast<std::size_t>(y) * chamfer_grid_side;
        int k = -1;
        for (int q = 0; q < side; ++q) {
            f[q] = seeded[q] ? static_cast<double>(static_cast<float>(row[q]) * static_cast<float>(row[q])) : dinf;
            if (f[q] == dinf) continue;
            const double fq = f[q] + static_cast<double>(q) * static_cast<double>(q);
            double s = -dinf;
            while (k >= 0) {
                const int pp = v[k];
                s = (fq - (f[pp] + static_cast<double>(pp) * static_cast<double>(pp))) / (2.0 * static_cast<double>(q - pp));
                if (s > z[k]) break;
                --k;
            }
            ++k;
            v[k] = q;
            z[k] = (k == 0) ? -dinf : s;
            z[k + 1] = dinf;
        }
        if (k < 0) { // no seed anywhere
            std::memset(row, 255, chamfer_grid_side);
            continue;
        }
        int j = 0;
        for (int q = 0; q < side; ++q) {
            while (z[j + 1] < static_cast<double>(q)) ++j;
            const int pp = v[j];
            const double dx = static_cast<double>(q - pp);
            const float d = std::sqrt(static_cast<float>(dx * dx + f[pp]));
            row[q] = d >= 255.0f ? std::uint8_t(255) : static_cast<std::uint8_t>(round_to_long(d));
        }
    }
    return true;
}

/// Describe the largest silhouette of `mask` and build its chamfer grid.
/// @param[in]  mask       binary mask, nonzero = foreground
/// @param[in]  workspace  observe_workspace_bytes(w, h) bytes
/// @param[out] out        descriptor, frame, float border and grid
inline describe_status observe_silhouette(mask_view mask, std::span<std::byte> workspace, observed_silhouette& out) noexcept {
    if (!mask.is_valid()) return describe_status::bad_view;
    if (workspace.size() < observe_workspace_bytes(mask.width, mask.height)) return describe_status::workspace_too_small;
    const std::size_t dbytes = describe_workspace_bytes(mask.width, mask.height);
    std::span<const point2i> contour;
    const describe_status st = describe_silhouette(mask, workspace.first(dbytes), out.descriptor, out.frame, &contour);
    if (st != describe_status::ok) return st;

    std::uint8_t* const grid = out.grid;
    const std::span<std::byte> dt_ws(workspace.data() + dbytes, workspace.size() - dbytes);

    const float h = static_cast<float>(out.frame.height);
    const float cx = static_cast<float>(out.frame.centre_x), cy = static_cast<float>(out.frame.centre_y);
    const float to_grid = 1.0f / (h * descriptor_border_step); // pixels -> normalised units
    constexpr float mid = static_cast<float>(chamfer_grid_side / 2);
    std::memset(grid, 0, chamfer_grid_bytes);
    auto mark = [&](float gx, float gy) {
        const long ix = round_to_long(gx), iy = round_to_long(gy);
        if (ix >= 0 && iy >= 0 && ix < long(chamfer_grid_side) && iy < long(chamfer_grid_side))
            grid[static_cast<std::size_t>(iy) * chamfer_grid_side + static_cast<std::size_t>(ix)] = 1;
    };
    // Border pixel centres in grid units, joined by straight steps of at most half a cell so a small
    // silhouette (grid finer than its pixels) still gives a closed curve.
    const std::size_t n = contour.size();
    for (std::size_t i = 0; i < n; ++i) {
        const point2i a = contour[i], b = contour[(i + 1) % n];
        const float ax = (static_cast<float>(a.x) + 0.5f - cx) * to_grid + mid, ay = (static_cast<float>(a.y) + 0.5f - cy) * to_grid + mid;
        const float bx = (static_cast<float>(b.x) + 0.5f - cx) * to_grid + mid, by = (static_cast<float>(b.y) + 0.5f - cy) * to_grid + mid;
        const float len = std::max(std::fabs(bx - ax), std::fabs(by - ay));
        const int steps = std::max(1, static_cast<int>(std::ceil(len * 2.0f)));
        for (int s = 0; s < steps; ++s) {
            const float t = static_cast<float>(s) / static_cast<float>(steps);
            mark(ax + t * (bx - ax), ay + t * (by - ay));
        }
    }
    if (!chamfer_grid_distances(grid, dt_ws)) return describe_status::workspace_too_small;

    point2f pts[descriptor_border_points];
    resample_contour(contour, std::span<point2f>(pts, descriptor_border_points));
    for (std::size_t i = 0; i < descriptor_border_points; ++i)
        out.border[i] = {(pts[i].x + 0.5f - cx) * to_grid, (pts[i].y + 0.5f - cy) * to_grid};
    return describe_status::ok;
}

/// One retrieved view.
struct lookup_hit {
    std::uint32_t view = 0;     ///< index into the library's views
    std::uint32_t rank_sum = 0; ///< turning rank + chamfer rank among the scanned views (0 = best on both)
    std::uint16_t turning = 0;  ///< turning SAD (x step / 128 = mean |d theta| in radians)
    std::uint16_t chamfer = 0;  ///< one-way chamfer sum over 56 points, normalised units
};

/// A run of consecutive views to scan.
struct view_range {
    std::uint32_t first = 0;
    std::uint32_t count = 0;
};

struct lookup_options {
    std::size_t hits = 50;          ///< k_max: hits returned at most
    std::size_t min_hits = 50;      ///< k_min: hits always returned (when that many were scanned)
    double max_rank_fraction = 1.0; ///< beyond k_min, keep a hit only if rank_sum <= this x 2 x scanned views
    /// true: lookup_scan runs lookup_scan_per_view (4 bytes a view of workspace, about 0.7 ms a frame
    /// faster on the default library's 63,360 views, BENCHMARKS.md); false: bounded memory.  Same hits.
    bool per_view = false;
};

/// Bounded-memory rank fusion (lookup_scan): the views with the 3072-4096 (lookup_heap_views)
/// smallest turning scores and as many of the smallest chamfer scores are kept while scanning; the ranks
/// of every view that can still reach the top k are exact from those alone whenever both heaps
/// reach further than the k-th best rank sum (measured: every frame of the held-out walk at k = 50
/// on the default library, whose 50th hit has a rank sum of 373 on average and 2,549 at most).
/// Otherwise a fallback rescans the views (histograms by bins, then exact counts inside the bins
/// that matter), still in the same workspace.  WHY: fused ranks need the score distribution of
/// every view, which the first version kept as 4 bytes per view (253 KB for the default library,
/// 2.5 MB for one ten times larger); this keeps 53 KB whatever the library's size.
inline constexpr std::size_t lookup_heap_views = 4096;
inline constexpr unsigned lookup_turning_bin_shift = 5; ///< fallback histogram bins of 32 turning levels
inline constexpr unsigned lookup_chamfer_bin_shift = 3; ///< and of 8 chamfer levels
inline constexpr std::size_t lookup_turning_bins = (lookup_turning_levels >> lookup_turning_bin_shift) + 1;
inline constexpr std::size_t lookup_chamfer_bins = (lookup_chamfer_levels >> lookup_chamfer_bin_shift) + 1;

namespace detail {
struct scored_view {
    std::uint32_t view;
    std::uint16_t turning, chamfer;
};
constexpr std::size_t lookup_bounded_bytes(std::size_t heap_views) noexcept {
    return 4 * 64 + heap_views * (sizeof(scored_view) + sizeof(std::uint16_t)) + 2 * scan_block_views * sizeof(std::uint16_t) +
           (lookup_turning_bins + 1 + lookup_chamfer_bins + 1) * sizeof(std::uint32_t);
}
} // namespace detail

/// Workspace for lookup_scan of up to `max_views` views: heaps of min(max_views, lookup_heap_views)
/// views (a small library needs no more than its own size), so 53 KB at most, however many views.
constexpr std::size_t lookup_workspace_bytes(std::size_t max_views = lookup_heap_views) noexcept {
    return detail::lookup_bounded_bytes(max_views < 64 ? 64 : max_views > lookup_heap_views ? lookup_heap_views : max_views);
}

/// Workspace for lookup_scan_per_view: 4 bytes per scanned view plus full-resolution histograms.
constexpr std::size_t lookup_per_view_workspace_bytes(std::size_t max_views) noexcept {
    return max_views * 2 * sizeof(std::uint16_t) + (lookup_turning_levels + lookup_chamfer_levels) * sizeof(std::uint32_t) + 64;
}

namespace detail {
// Hit order: smaller rank sum first, then the smaller raw sum, then the smaller view index.
inline bool hit_before(const lookup_hit& a, const lookup_hit& b) noexcept {
    if (a.rank_sum != b.rank_sum) return a.rank_sum < b.rank_sum;
    const unsigned sa = unsigned(a.turning) + a.chamfer, sb = unsigned(b.turning) + b.chamfer;
    if (sa != sb) return sa < sb;
    return a.view < b.view;
}

inline std::size_t scanned_views(std::span<const silhouette_descriptor> views, std::span<const view_range> ranges) noexcept {
    std::size_t total = 0;
    for (const view_range r : ranges) {
        if (r.first >= views.size()) continue;
        total += std::min<std::size_t>(r.count, views.size() - r.first);
    }
    return total;
}

// Both scores of every scanned view, block by block into `bt`/`bc` (scan_block_views each), then
// fn(view, turning, chamfer) in view order within the ranges.
template <class Fn>
void for_each_score(const observed_silhouette& obs, std::span<const silhouette_descriptor> views, std::span<const view_range> ranges,
                    std::uint16_t* bt, std::uint16_t* bc, Fn&& fn) noexcept {
    for (const view_range r : ranges) {
        if (r.first >= views.size()) continue;
        const std::size_t c = std::min<std::size_t>(r.count, views.size() - r.first);
        for (std::size_t b = 0; b < c; b += scan_block_views) {
            const std::size_t n = std::min(scan_block_views, c - b);
            scan_scores_batch(views.data() + r.first + b, n, obs.descriptor.turning, obs.grid, bt, bc);
            for (std::size_t i = 0; i < n; ++i) fn(static_cast<std::uint32_t>(r.first + b + i), bt[i], bc[i]);
        }
    }
}

// Keep the k best of `h` in the max-heap out[0..kept) (out[0] the worst kept).
inline void offer_hit(std::span<lookup_hit> out, std::size_t k, std::size_t& kept, const lookup_hit& h) noexcept {
    const auto worse = [](const lookup_hit& a, const lookup_hit& b) { return hit_before(a, b); };
    if (kept < k) {
        out[kept++] = h;
        std::push_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(kept), worse);
    } else if (hit_before(h, out[0])) {
        std::pop_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(k), worse);
        out[k - 1] = h;
        std::push_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(k), worse);
    }
}

// Sort the kept hits best first and cut beyond k_min at the rank-fraction threshold.
inline std::size_t finish_hits(std::span<lookup_hit> out, std::size_t kept, std::size_t total, const lookup_options& options) noexcept {
    const auto worse = [](const lookup_hit& a, const lookup_hit& b) { return hit_before(a, b); };
    std::sort_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(kept), worse);
    const double limit = options.max_rank_fraction * 2.0 * static_cast<double>(total);
    std::size_t n = kept;
    while (n > options.min_hits && static_cast<double>(out[n - 1].rank_sum) > limit) --n;
    return n;
}

// Exact top k without the heaps: bin histograms, an upper bound B on the k-th rank sum from them,
// then exact counts over the levels of the bins that can hold a hit, in chunks of `fine` counters
// (whole bins), each chunk pair two more passes.  Needs `fine` >= one bin of each measure.
inline std::size_t lookup_fallback(const observed_silhouette& obs, std::span<const silhouette_descriptor> views,
                                   std::span<const view_range> ranges, std::uint16_t* bt, std::uint16_t* bc, std::uint32_t* hist_t,
                                   std::uint32_t* hist_c, std::uint32_t* fine, std::size_t fine_count, std::span<lookup_hit> out,
                                   std::size_t k, std::size_t total, const lookup_options& options, std::uint32_t& passes) noexcept {
    constexpr unsigned st = lookup_turning_bin_shift, sc = lookup_chamfer_bin_shift;
    // Pass: bin counts, then exclusive prefix sums: hist[b] = views in bins before b.
    std::memset(hist_t, 0, (lookup_turning_bins + 1) * sizeof(std::uint32_t));
    std::memset(hist_c, 0, (lookup_chamfer_bins + 1) * sizeof(std::uint32_t));
    for_each_score(obs, views, ranges, bt, bc, [&](std::uint32_t, std::uint16_t t, std::uint16_t c) {
        ++hist_t[t >> st];
        ++hist_c[c >> sc];
    });
    ++passes;
    std::uint32_t run = 0;
    for (std::size_t b = 0; b <= lookup_turning_bins; ++b) {
        const std::uint32_t c = hist_t[b];
        hist_t[b] = run;
        run += c;
    }
    run = 0;
    for (std::size_t b = 0; b <= lookup_chamfer_bins; ++b) {
        const std::uint32_t c = hist_c[b];
        hist_c[b] = run;
        run += c;
    }
    // Pass: B = the k-th smallest upper bound of a rank sum (a view's rank is below the count of
    // views in the bins up to and including its own).
    std::size_t kept = 0;
    const auto larger = [](const lookup_hit& a, const lookup_hit& b) { return a.rank_sum < b.rank_sum; };
    for_each_score(obs, views, ranges, bt, bc, [&](std::uint32_t, std::uint16_t t, std::uint16_t c) {
        lookup_hit h{};
        h.rank_sum = (hist_t[(t >> st) + 1] - 1) + (hist_c[(c >> sc) + 1] - 1);
        if (kept < k) {
            out[kept++] = h;
            std::push_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(kept), larger);
        } else if (h.rank_sum < out[0].rank_sum) {
            std::pop_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(k), larger);
            out[k - 1] = h;
            std::push_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(k), larger);
        }
    });
    ++passes;
    const std::uint32_t bound = out[0].rank_sum;
    // Bins a hit can lie in: those whose views all rank at most B (a prefix); from the first
    // non-empty one.
    std::size_t t0 = 0, t1 = 0, c0 = 0, c1 = 0;
    while (t0 < lookup_turning_bins && hist_t[t0 + 1] == 0) ++t0;
    while (t1 < lookup_turning_bins && hist_t[t1] <= bound) ++t1;
    while (c0 < lookup_chamfer_bins && hist_c[c0 + 1] == 0) ++c0;
    while (c1 < lookup_chamfer_bins && hist_c[c1] <= bound) ++c1;
    const std::size_t half = fine_count / 2;
    const std::size_t chunk_t = std::max<std::size_t>(1, (half >> st)), chunk_c = std::max<std::size_t>(1, (half >> sc));
    kept = 0;
    for (std::size_t a = t0; a < t1; a += chunk_t) {
        const std::size_t a1 = std::min(t1, a + chunk_t);
        for (std::size_t b = c0; b < c1; b += chunk_c) {
            const std::size_t b1 = std::min(c1, b + chunk_c);
            // Exact counts per level inside bins [a, a1) and [b, b1), then exclusive prefix sums
            // from the counts of the bins before them.
            std::uint32_t* ft = fine;
            std::uint32_t* fc = fine + ((a1 - a) << st);
            const std::size_t lt = a << st, nt = (a1 - a) << st, lc = b << sc, nc = (b1 - b) << sc;
            std::memset(ft, 0, nt * sizeof(std::uint32_t));
            std::memset(fc, 0, nc * sizeof(std::uint32_t));
            for_each_score(obs, views, ranges, bt, bc, [&](std::uint32_t, std::uint16_t t, std::uint16_t c) {
                if (t >= lt && t < lt + nt) ++ft[t - lt];
                if (c >= lc && c < lc + nc) ++fc[c - lc];
            });
            std::uint32_t r = hist_t[a];
            for (std::size_t i = 0; i < nt; ++i) {
                const std::uint32_t c = ft[i];
                ft[i] = r;
                r += c;
            }
            r = hist_c[b];
            for (std::size_t i = 0; i < nc; ++i) {
                const std::uint32_t c = fc[i];
                fc[i] = r;
                r += c;
            }
            for_each_score(obs, views, ranges, bt, bc, [&](std::uint32_t v, std::uint16_t t, std::uint16_t c) {
                if (t < lt || t >= lt + nt || c < lc || c >= lc + nc) return;
                offer_hit(out, k, kept, {v, ft[t - lt] + fc[c - lc], t, c});
            });
            passes += 2;
        }
    }
    return finish_hits(out, kept, total, options);
}

// lookup_scan with a given heap size and fallback chunk (tests force the fallback with small ones).
// `workspace` needs lookup_bounded_bytes(heap_views).  passes: full scans of the views it took.
inline std::size_t lookup_scan_bounded(const observed_silhouette& obs, std::span<const silhouette_descriptor> views,
                                       std::span<const view_range> ranges, std::span<std::byte> workspace, std::span<lookup_hit> out,
                                       const lookup_options& options, std::size_t heap_views, std::uint32_t* passes_out = nullptr) noexcept {
    std::uint32_t passes = 0;
    if (passes_out) *passes_out = 0;
    const std::size_t total = scanned_views(views, ranges);
    const std::size_t k = std::min({options.hits, out.size(), total});
    const std::size_t H = heap_views;
    if (k == 0 || H < 64 || workspace.size() < lookup_bounded_bytes(H)) return 0;
    std::byte* p = align_up(workspace.data(), 64);
    auto* heap_t = reinterpret_cast<scored_view*>(p);
    p = align_up(p + H * sizeof(scored_view), 64);
    auto* heap_c = reinterpret_cast<std::uint16_t*>(p);
    p = align_up(p + H * sizeof(std::uint16_t), 64);
    auto* bt = reinterpret_cast<std::uint16_t*>(p);
    auto* bc = bt + scan_block_views;
    p = align_up(p + 2 * scan_block_views * sizeof(std::uint16_t), 64);
    auto* hist_t = reinterpret_cast<std::uint32_t*>(p);
    auto* hist_c = hist_t + lookup_turning_bins + 1;

    // One pass: every view whose turning score is below a threshold m_t (with its chamfer), and
    // every chamfer score below m_c.  A buffer that fills is cut to its `keep` smallest (by
    // nth_element; ties at the cut leave with it) and its threshold lowered to the cut value, so
    // a view that is not kept always has a score >= the final threshold: ranks below m_t are counts
    // within the buffer, and a view at or beyond it ranks >= l_t on turning alone.  (Amortised
    // O(1) a view: a heap of the H best cost as much again as the scan itself.)
    const auto t_less = [](const scored_view& a, const scored_view& b) { return a.turning < b.turning; };
    const std::size_t keep = H - H / 4;
    std::size_t nt = 0, nc = 0;
    std::uint32_t m_t = 0x10000u, m_c = 0x10000u; // nothing cut yet: every view is in
    auto cut_t = [&] {
        std::nth_element(heap_t, heap_t + keep, heap_t + nt, t_less);
        m_t = heap_t[keep].turning;
        std::size_t j = 0;
        for (std::size_t i = 0; i < nt; ++i)
            if (heap_t[i].turning < m_t) heap_t[j++] = heap_t[i];
        nt = j;
    };
    auto cut_c = [&] {
        std::nth_element(heap_c, heap_c + keep, heap_c + nc);
        m_c = heap_c[keep];
        std::size_t j = 0;
        for (std::size_t i = 0; i < nc; ++i)
            if (heap_c[i] < m_c) heap_c[j++] = heap_c[i];
        nc = j;
    };
    for_each_score(obs, views, ranges, bt, bc, [&](std::uint32_t v, std::uint16_t t, std::uint16_t c) {
        if (t < m_t) {
            if (nt == H) cut_t();
            if (t < m_t) heap_t[nt++] = {v, t, c};
        }
        if (c < m_c) {
            if (nc == H) cut_c();
            if (c < m_c) heap_c[nc++] = c;
        }
    });
    ++passes;
    const bool full_t = m_t < 0x10000u, full_c = m_c < 0x10000u;
    std::sort(heap_t, heap_t + nt, t_less);
    std::sort(heap_c, heap_c + nc);
    const std::size_t l_t = nt, l_c = nc; // every kept score is below its threshold
    std::size_t kept = 0, first_equal = 0;
    for (std::size_t i = 0; i < nt; ++i) {
        const scored_view& e = heap_t[i];
        if (i == 0 || e.turning != heap_t[i - 1].turning) first_equal = i;
        if (e.turning >= m_t) break;
        if (e.chamfer >= m_c) continue;
        const std::size_t rc = static_cast<std::size_t>(std::lower_bound(heap_c, heap_c + nc, e.chamfer) - heap_c);
        offer_hit(out, k, kept, {e.view, static_cast<std::uint32_t>(first_equal + rc), e.turning, e.chamfer});
    }
    // Exact when no view outside can beat the k-th kept: its rank sum is >= l_t (or l_c) > B.
    const std::uint64_t bound = kept == k ? out[0].rank_sum : ~std::uint64_t{0};
    const bool exact = (!full_t || l_t > bound) && (!full_c || l_c > bound);
    if (exact) {
        if (passes_out) *passes_out = passes;
        return finish_hits(out, kept, total, options);
    }
    auto* fine = reinterpret_cast<std::uint32_t*>(heap_t); // the heaps are spent: their bytes hold the exact counts
    const std::size_t fine_count = (H * (sizeof(scored_view) + sizeof(std::uint16_t))) / sizeof(std::uint32_t);
    const std::size_t n = lookup_fallback(obs, views, ranges, bt, bc, hist_t, hist_c, fine, fine_count, out, k, total, options, passes);
    if (passes_out) *passes_out = passes;
    return n;
}
} // namespace detail

inline std::size_t lookup_scan_per_view(const observed_silhouette& obs, std::span<const silhouette_descriptor> views,
                                        std::span<const view_range> ranges, std::span<std::byte> workspace,
                                        std::span<lookup_hit> out, const lookup_options& options = {}) noexcept;

/// Workspace lookup_scan needs for `max_views` views with these options.
constexpr std::size_t lookup_workspace_bytes(std::size_t max_views, const lookup_options& options) noexcept {
    return options.per_view ? lookup_per_view_workspace_bytes(max_views) : lookup_workspace_bytes(max_views);
}

/// Scan `ranges` of `views` and return the best hits by rank sum, best first.
/// @param[in]  obs        the observed frame (observe_silhouette)
/// @param[in]  views      all the library's views
/// @param[in]  ranges     view ranges to scan (ranges past the end are clipped)
/// @param[in]  workspace  lookup_workspace_bytes(views in the library, options): at most 53 KB for
///                        any library, unless options.per_view
/// @param[out] out        at least options.hits entries
/// @param[out] passes     optional: passes over the views it took (1 unless the fallback ran)
/// @return hits written
inline std::size_t lookup_scan(const observed_silhouette& obs, std::span<const silhouette_descriptor> views,
                               std::span<const view_range> ranges, std::span<std::byte> workspace,
                               std::span<lookup_hit> out, const lookup_options& options = {}, std::uint32_t* passes = nullptr) noexcept {
    if (options.per_view) return lookup_scan_per_view(obs, views, ranges, workspace, out, options);
    // The heaps the workspace holds (lookup_workspace_bytes(n) holds min(n, lookup_heap_views)).
    const std::size_t fixed = detail::lookup_bounded_bytes(0);
    std::size_t heap = workspace.size() > fixed ? (workspace.size() - fixed) / (sizeof(detail::scored_view) + sizeof(std::uint16_t)) : 0;
    heap = std::min(heap, lookup_heap_views);
    return detail::lookup_scan_bounded(obs, views, ranges, workspace, out, options, heap, passes);
}

/// The first version of lookup_scan, kept as the reference and for the memory/speed trade-off
/// (docs/embedded.md): both scores of every view stored (4 bytes a view), full-resolution
/// histograms, ranks by counting.  Same hits as lookup_scan.
/// @param[in] workspace  lookup_per_view_workspace_bytes(total views in ranges)
inline std::size_t lookup_scan_per_view(const observed_silhouette& obs, std::span<const silhouette_descriptor> views,
                                        std::span<const view_range> ranges, std::span<std::byte> workspace,
                                        std::span<lookup_hit> out, const lookup_options& options) noexcept {
    const std::size_t total = detail::scanned_views(views, ranges);
    const std::size_t k = std::min({options.hits, out.size(), total});
    if (k == 0 || workspace.size() < lookup_per_view_workspace_bytes(total)) return 0;
    std::byte* p = detail::align_up(workspace.data(), 64);
    auto* hist_t = reinterpret_cast<std::uint32_t*>(p);
    auto* hist_c = hist_t + lookup_turning_levels;
    auto* score_t = reinterpret_cast<std::uint16_t*>(hist_c + lookup_chamfer_levels);
    auto* score_c = score_t + total;

    // Pass 1: both scores for every scanned view.
    std::size_t at = 0;
    for (const view_range r : ranges) {
        if (r.first >= views.size()) continue;
        const std::size_t c = std::min<std::size_t>(r.count, views.size() - r.first);
        scan_scores_batch(views.data() + r.first, c, obs.descriptor.turning, obs.grid, score_t + at, score_c + at);
        at += c;
    }
    // Ranks by counting: rank of a score = number of views with a strictly smaller one.
    std::memset(hist_t, 0, (lookup_turning_levels + lookup_chamfer_levels) * sizeof(std::uint32_t));
    for (std::size_t i = 0; i < total; ++i) {
        ++hist_t[score_t[i]];
        ++hist_c[score_c[i]];
    }
    std::uint32_t run = 0;
    for (std::size_t s = 0; s < lookup_turning_levels; ++s) {
        const std::uint32_t c = hist_t[s];
        hist_t[s] = run;
        run += c;
    }
    run = 0;
    for (std::size_t s = 0; s < lookup_chamfer_levels; ++s) {
        const std::uint32_t c = hist_c[s];
        hist_c[s] = run;
        run += c;
    }
    // Pass 2: a max-heap of the k best (out[0] is the worst kept).
    std::size_t kept = 0;
    at = 0;
    const auto worse = [](const lookup_hit& a, const lookup_hit& b) { return detail::hit_before(a, b); };
    for (const view_range r : ranges) {
        if (r.first >= views.size()) continue;
        const std::size_t c = std::min<std::size_t>(r.count, views.size() - r.first);
        for (std::size_t i = 0; i < c; ++i, ++at) {
            const lookup_hit h{r.first + static_cast<std::uint32_t>(i), hist_t[score_t[at]] + hist_c[score_c[at]], score_t[at],
                               score_c[at]};
            if (kept < k) {
                out[kept++] = h;
                std::push_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(kept), worse);
            } else if (detail::hit_before(h, out[0])) {
                std::pop_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(k), worse);
                out[k - 1] = h;
                std::push_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(k), worse);
            }
        }
    }
    std::sort_heap(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(kept), worse);
    // Threshold beyond k_min.
    const double limit = options.max_rank_fraction * 2.0 * static_cast<double>(total);
    std::size_t n = kept;
    while (n > options.min_hits && static_cast<double>(out[n - 1].rank_sum) > limit) --n;
    return n;
}

/// Scan the whole library.
inline std::size_t lookup_scan(const observed_silhouette& obs, std::span<const silhouette_descriptor> views,
                               std::span<std::byte> workspace, std::span<lookup_hit> out,
                               const lookup_options& options = {}, std::uint32_t* passes = nullptr) noexcept {
    const view_range all{0, static_cast<std::uint32_t>(views.size())};
    return lookup_scan(obs, views, std::span<const view_range>(&all, 1), workspace, out, options, passes);
}
inline std::size_t lookup_scan_per_view(const observed_silhouette& obs, std::span<const silhouette_descriptor> views,
                                        std::span<std::byte> workspace, std::span<lookup_hit> out,
                                        const lookup_options& options = {}) noexcept {
    const view_range all{0, static_cast<std::uint32_t>(views.size())};
    return lookup_scan_per_view(obs, views, std::span<const view_range>(&all, 1), workspace, out, options);
}

/// Reverse chamfer term of Eq. 3: mean distance (normalised units) from the observed border's
/// 56 points to the closed polyline through a stored view's 56 border points.
inline float observed_to_view_chamfer(const observed_silhouette& obs, const silhouette_descriptor& view) noexcept {
    // The polyline's segments a -> a + d, padded to whole groups of four (a padding segment repeats
    // the first one, which changes no minimum).
    constexpr std::size_t n = descriptor_border_points, groups = (n + 3) / 4;
    alignas(16) float ax[4 * groups], ay[4 * groups], dx[4 * groups], dy[4 * groups], len2[4 * groups];
    for (std::size_t i = 0; i < 4 * groups; ++i) {
        const std::size_t a = i < n ? i : 0, b = a + 1 == n ? 0 : a + 1;
        ax[i] = static_cast<float>(view.border[a][0]);
        ay[i] = static_cast<float>(view.border[a][1]);
        dx[i] = static_cast<float>(view.border[b][0]) - ax[i];
        dy[i] = static_cast<float>(view.border[b][1]) - ay[i];
        len2[i] = dx[i] * dx[i] + dy[i] * dy[i];
    }
    float sum = 0;
    for (std::size_t j = 0; j < n; ++j) {
        const float qx = obs.border[j].x, qy = obs.border[j].y;
#if defined(__SSE2__)
        // Four segments at a time, each lane the scalar arithmetic below operation for operation
        // (IEEE division and min/max are exact), so the result is the same to the bit.  WHY: the
        // chain scores every hit with this (56 x 56 point-segment distances), 14% of the chain's
        // instructions before (callgrind: BENCHMARKS.md, issue 18's speed).
        const __m128 vqx = _mm_set1_ps(qx), vqy = _mm_set1_ps(qy), zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
        __m128 best = _mm_set1_ps(1e30f);
        for (std::size_t g = 0; g < 4 * groups; g += 4) {
            const __m128 vax = _mm_load_ps(ax + g), vay = _mm_load_ps(ay + g), vdx = _mm_load_ps(dx + g), vdy = _mm_load_ps(dy + g);
            const __m128 vl = _mm_load_ps(len2 + g);
            const __m128 num = _mm_add_ps(_mm_mul_ps(_mm_sub_ps(vqx, vax), vdx), _mm_mul_ps(_mm_sub_ps(vqy, vay), vdy));
            __m128 t = _mm_and_ps(_mm_cmpgt_ps(vl, zero), _mm_div_ps(num, vl)); // len2 > 0 ? num / len2 : 0
            t = _mm_min_ps(_mm_max_ps(t, zero), one);                             // std::clamp(t, 0, 1)
            const __m128 ex = _mm_sub_ps(_mm_add_ps(vax, _mm_mul_ps(t, vdx)), vqx);
            const __m128 ey = _mm_sub_ps(_mm_add_ps(vay, _mm_mul_ps(t, vdy)), vqy);
            best = _mm_min_ps(best, _mm_add_ps(_mm_mul_ps(ex, ex), _mm_mul_ps(ey, ey)));
        }
        alignas(16) float lane[4];
        _mm_store_ps(lane, best);
        sum += std::sqrt(std::min(std::min(lane[0], lane[1]), std::min(lane[2], lane[3])));
#else
        float best = 1e30f;
        for (std::size_t i = 0; i < n; ++i) {
            float t = len2[i] > 0 ? ((qx - ax[i]) * dx[i] + (qy - ay[i]) * dy[i]) / len2[i] : 0.0f;
            t = std::clamp(t, 0.0f, 1.0f);
            const float ex = ax[i] + t * dx[i] - qx, ey = ay[i] + t * dy[i] - qy;
            best = std::min(best, ex * ex + ey * ey);
        }
        sum += std::sqrt(best);
#endif
    }
    return sum / static_cast<float>(n);
}

/// Symmetric chamfer zeta (Eq. 3) between an observed frame and a stored view, each direction
/// averaged over its points, in PIXELS of the observed frame.
inline float silhouette_mismatch_px(const observed_silhouette& obs, const silhouette_descriptor& view,
                                    std::uint16_t chamfer_sum) noexcept {
    const float unit = static_cast<float>(obs.frame.height) * descriptor_border_step;
    const float forward = static_cast<float>(chamfer_sum) / static_cast<float>(descriptor_border_points);
    return unit * (forward + observed_to_view_chamfer(obs, view));
}

} // namespace silo
