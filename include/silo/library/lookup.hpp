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
#include "silo/contour/resample_contour.hpp"
#include "silo/features/distance_transform.hpp"
#include "silo/features/silhouette_descriptor.hpp"
#include "silo/library/scan_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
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

/// Workspace for observe_silhouette on a w x h mask.
constexpr std::size_t observe_workspace_bytes(int w, int h) noexcept {
    return describe_workspace_bytes(w, h) + 64 + chamfer_grid_bytes + 64 + chamfer_grid_bytes * sizeof(float) + 64 +
           distance_transform_workspace_bytes(static_cast<int>(chamfer_grid_side), static_cast<int>(chamfer_grid_side));
}

namespace detail {
inline std::byte* align_up(std::byte* p, std::size_t a) noexcept {
    const auto m = reinterpret_cast<std::uintptr_t>(p) % a;
    return m ? p + (a - m) : p;
}
} // namespace detail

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

    std::byte* p = detail::align_up(workspace.data() + dbytes, 64);
    auto* grid_mask = reinterpret_cast<std::uint8_t*>(p);
    p = detail::align_up(p + chamfer_grid_bytes, 64);
    auto* dist = reinterpret_cast<float*>(p);
    p = detail::align_up(p + chamfer_grid_bytes * sizeof(float), 64);
    const std::span<std::byte> dt_ws(p, static_cast<std::size_t>(workspace.data() + workspace.size() - p));

    const float h = static_cast<float>(out.frame.height);
    const float cx = static_cast<float>(out.frame.centre_x), cy = static_cast<float>(out.frame.centre_y);
    const float to_grid = 1.0f / (h * descriptor_border_step); // pixels -> normalised units
    constexpr float mid = static_cast<float>(chamfer_grid_side / 2);
    std::memset(grid_mask, 0, chamfer_grid_bytes);
    auto mark = [&](float gx, float gy) {
        const long ix = std::lround(gx), iy = std::lround(gy);
        if (ix >= 0 && iy >= 0 && ix < long(chamfer_grid_side) && iy < long(chamfer_grid_side))
            grid_mask[static_cast<std::size_t>(iy) * chamfer_grid_side + static_cast<std::size_t>(ix)] = 1;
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
    const int side = static_cast<int>(chamfer_grid_side);
    const mask_view gm(grid_mask, side, side);
    const mutable_float_view dv(dist, side, side);
    if (distance_transform(gm, dt_ws, dv) != dt_status::ok) return describe_status::workspace_too_small;
    for (std::size_t i = 0; i < chamfer_grid_bytes; ++i) {
        const float d = dist[i];
        out.grid[i] = d >= 255.0f ? std::uint8_t(255) : static_cast<std::uint8_t>(std::lround(d));
    }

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
};

/// Workspace for a scan of up to `max_views` views.
constexpr std::size_t lookup_workspace_bytes(std::size_t max_views) noexcept {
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
} // namespace detail

/// Scan `ranges` of `views` and return the best hits by rank sum, best first.
/// @param[in]  obs        the observed frame (observe_silhouette)
/// @param[in]  views      all the library's views
/// @param[in]  ranges     view ranges to scan (ranges past the end are clipped)
/// @param[in]  workspace  lookup_workspace_bytes(total views in ranges)
/// @param[out] out        at least options.hits entries
/// @return hits written
inline std::size_t lookup_scan(const observed_silhouette& obs, std::span<const silhouette_descriptor> views,
                               std::span<const view_range> ranges, std::span<std::byte> workspace,
                               std::span<lookup_hit> out, const lookup_options& options = {}) noexcept {
    std::size_t total = 0;
    for (const view_range r : ranges) {
        if (r.first >= views.size()) continue;
        total += std::min<std::size_t>(r.count, views.size() - r.first);
    }
    const std::size_t k = std::min({options.hits, out.size(), total});
    if (k == 0 || workspace.size() < lookup_workspace_bytes(total)) return 0;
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
                               const lookup_options& options = {}) noexcept {
    const view_range all{0, static_cast<std::uint32_t>(views.size())};
    return lookup_scan(obs, views, std::span<const view_range>(&all, 1), workspace, out, options);
}

/// Reverse chamfer term of Eq. 3: mean distance (normalised units) from the observed border's
/// 56 points to the closed polyline through a stored view's 56 border points.
inline float observed_to_view_chamfer(const observed_silhouette& obs, const silhouette_descriptor& view) noexcept {
    float px[descriptor_border_points], py[descriptor_border_points];
    for (std::size_t i = 0; i < descriptor_border_points; ++i) {
        px[i] = static_cast<float>(view.border[i][0]);
        py[i] = static_cast<float>(view.border[i][1]);
    }
    float sum = 0;
    for (std::size_t j = 0; j < descriptor_border_points; ++j) {
        const float qx = obs.border[j].x, qy = obs.border[j].y;
        float best = 1e30f;
        for (std::size_t i = 0; i < descriptor_border_points; ++i) {
            const std::size_t i2 = i + 1 == descriptor_border_points ? 0 : i + 1;
            const float ax = px[i], ay = py[i], dx = px[i2] - ax, dy = py[i2] - ay;
            const float len2 = dx * dx + dy * dy;
            float t = len2 > 0 ? ((qx - ax) * dx + (qy - ay) * dy) / len2 : 0.0f;
            t = std::clamp(t, 0.0f, 1.0f);
            const float ex = ax + t * dx - qx, ey = ay + t * dy - qy;
            best = std::min(best, ex * ex + ey * ey);
        }
        sum += std::sqrt(best);
    }
    return sum / static_cast<float>(descriptor_border_points);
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
