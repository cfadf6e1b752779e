// silo/features/distance_transform.hpp - exact Euclidean distance transform.
//
// What: for every pixel, the Euclidean distance to the nearest seed pixel,
//   exactly (not a chamfer-mask approximation), by Felzenszwalb & Huttenlocher's
//   two separable passes: a 1-D scan down the columns, then the lower envelope
//   of parabolas along each row.  Seeds are a mask's nonzero pixels (the
//   observed border drawn into a mask), its zero pixels (OpenCV's "distance to
//   the closest zero pixel"), or a list of points (a traced contour).
// Input -> output: W x H seeds -> W x H float distances (distance_transform)
//   or squared distances (distance_transform_sq); optionally the W x H index
//   y*W + x of the nearest seed (the Voronoi labels, which give chamfer
//   correspondences).  With no seed at all every distance is +infinity and
//   every label -1.  Squared distances are integers, exact in float while they
//   are below 2^24 (any image up to 2896 x 2896).
// Complexity: O(W*H) time.  Memory: caller workspace of
//   distance_transform_workspace_bytes(W, H) bytes (about 28 * W bytes); the
//   outputs are caller images with any stride; no allocation.
// Errors: dt_status: bad_view, size_mismatch (outputs not W x H, or W*H does
//   not fit the int32 labels), workspace_too_small.
#ifndef SILO_FEATURES_DISTANCE_TRANSFORM_HPP_INCLUDED
#define SILO_FEATURES_DISTANCE_TRANSFORM_HPP_INCLUDED

#include "silo/base/image_view.hpp"
#include "silo/base/point.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace silo {

enum class dt_status : std::uint8_t {
    ok = 0,
    bad_view,            ///< an input or output view is not valid
    size_mismatch,       ///< outputs differ from the input size, or W*H exceeds the int32 label range
    workspace_too_small, ///< workspace < distance_transform_workspace_bytes(W, H)
};

constexpr const char* to_string(dt_status s) noexcept {
    switch (s) {
    case dt_status::ok: return "ok";
    case dt_status::bad_view: return "bad_view";
    case dt_status::size_mismatch: return "size_mismatch";
    case dt_status::workspace_too_small: return "workspace_too_small";
    }
    return "unknown";
}

/// Which mask pixels are seeds (distance 0).
enum class dt_seeds : std::uint8_t {
    nonzero, ///< distance to the nearest nonzero pixel (e.g. to a drawn border)
    zero,    ///< distance to the nearest zero pixel (OpenCV's distanceTransform meaning)
};

/// Bytes of workspace the distance transforms need for a W x H image (includes alignment slack).
constexpr std::size_t distance_transform_workspace_bytes(int width, int height) noexcept {
    if (width <= 0 || height <= 0) return 0;
    const std::size_t w = static_cast<std::size_t>(width);
    // f[w], z[w+1] (double) then column scan, envelope vertices, row labels (int32).
    return alignof(double) - 1u + sizeof(double) * (2u * w + 1u) + sizeof(std::int32_t) * 3u * w;
}

namespace detail {

struct edt_workspace {
    double* f;           // one row of squared column distances
    double* z;           // envelope breakpoints, w + 1
    std::int32_t* col;   // per column: last / next seed row in the column scans
    std::int32_t* v;     // envelope parabola apexes
    std::int32_t* rowlab; // one row of nearest-seed rows from the column pass
};

inline edt_workspace edt_carve(std::span<std::byte> ws, int width) noexcept {
    const std::size_t w = static_cast<std::size_t>(width);
    const std::uintptr_t addr = reinterpret_cast<std::uintptr_t>(ws.data());
    const std::uintptr_t pad = (alignof(double) - addr % alignof(double)) % alignof(double);
    double* d = reinterpret_cast<double*>(ws.data() + pad);
    std::int32_t* i = reinterpret_cast<std::int32_t*>(d + 2u * w + 1u);
    return {d, d + w, i, i + w, i + 2u * w};
}

inline dt_status edt_check(int w, int h, std::size_t ws_bytes, mutable_float_view out, mutable_index_view nearest) noexcept {
    if (!out.is_valid() || !nearest.is_valid()) return dt_status::bad_view;
    if (out.width != w || out.height != h) return dt_status::size_mismatch;
    if (nearest.data != nullptr && (nearest.width != w || nearest.height != h)) return dt_status::size_mismatch;
    if (static_cast<std::size_t>(w) * static_cast<std::size_t>(h) >
        static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
        return dt_status::size_mismatch;
    if (w > 0 && h > 0 && ws_bytes < distance_transform_workspace_bytes(w, h)) return dt_status::workspace_too_small;
    return dt_status::ok;
}

// `out` holds 0 at seeds and +inf elsewhere on entry; squared distances on exit.
inline void edt_passes(edt_workspace ws, mutable_float_view out, mutable_index_view nearest) noexcept {
    const int w = out.width;
    const int h = out.height;
    constexpr float far = std::numeric_limits<float>::infinity();
    const bool labels = nearest.data != nullptr;

    // Pass 1, columns: the 1-D distance to the nearest seed above, then below.  Swept row by
    // row (all columns at once) so memory is read in order.  Labels temporarily hold the row.
    for (int x = 0; x < w; ++x) ws.col[x] = -1;
    for (int y = 0; y < h; ++y) {
        float* o = out.row(y);
        std::int32_t* lab = labels ? nearest.row(y) : nullptr;
        for (int x = 0; x < w; ++x) {
            if (o[x] == 0.0f) ws.col[x] = y;
            else if (ws.col[x] >= 0) {
                const float d = static_cast<float>(y - ws.col[x]);
                o[x] = d * d;
            }
            if (labels) lab[x] = ws.col[x];
        }
    }
    for (int x = 0; x < w; ++x) ws.col[x] = -1;
    for (int y = h - 1; y >= 0; --y) {
        float* o = out.row(y);
        std::int32_t* lab = labels ? nearest.row(y) : nullptr;
        for (int x = 0; x < w; ++x) {
            if (o[x] == 0.0f) ws.col[x] = y;
            else if (ws.col[x] >= 0) {
                const float d = static_cast<float>(ws.col[x] - y);
                if (d * d < o[x]) {
                    o[x] = d * d;
                    if (labels) lab[x] = ws.col[x];
                }
            }
        }
    }

    // Pass 2, rows: D(x) = min over x' of (x - x')^2 + f(x'), the lower envelope of parabolas
    // with apexes (x', f(x')).  Columns without any seed (f = inf) add no parabola.
    constexpr double dinf = std::numeric_limits<double>::infinity();
    for (int y = 0; y < h; ++y) {
        float* o = out.row(y);
        std::int32_t* lab = labels ? nearest.row(y) : nullptr;
        int k = -1;
        for (int q = 0; q < w; ++q) {
            ws.f[q] = static_cast<double>(o[q]);
            if (labels) ws.rowlab[q] = lab[q];
            if (ws.f[q] == dinf) continue;
            const double fq = ws.f[q] + static_cast<double>(q) * static_cast<double>(q);
            double s = -dinf;
            while (k >= 0) {
                const int p = ws.v[k];
                // Where parabola q overtakes parabola p; exact enough in double: the numerator
                // is an integer below 2^53 and a flip needs an error of 1/(2W).
                s = (fq - (ws.f[p] + static_cast<double>(p) * static_cast<double>(p))) / (2.0 * static_cast<double>(q - p));
                if (s > ws.z[k]) break;
                --k; // parabola p is hidden by q everywhere it was lowest
            }
            ++k;
            ws.v[k] = q;
            ws.z[k] = (k == 0) ? -dinf : s;
            ws.z[k + 1] = dinf;
        }
        if (k < 0) { // no seed reaches this row
            for (int q = 0; q < w; ++q) {
                o[q] = far;
                if (labels) lab[q] = -1;
            }
            continue;
        }
        int j = 0;
        for (int q = 0; q < w; ++q) {
            while (ws.z[j + 1] < static_cast<double>(q)) ++j;
            const int p = ws.v[j];
            const double dx = static_cast<double>(q - p);
            o[q] = static_cast<float>(dx * dx + ws.f[p]);
            if (labels) lab[q] = ws.rowlab[p] * w + p;
        }
    }
}

inline void edt_sqrt(mutable_float_view out) noexcept {
    for (int y = 0; y < out.height; ++y) {
        float* o = out.row(y);
        for (int x = 0; x < out.width; ++x) o[x] = std::sqrt(o[x]);
    }
}

} // namespace detail

/// Squared Euclidean distance of every pixel to the nearest seed of a mask.
/// @param[in]  mask       W x H; seeds are its nonzero (or, with dt_seeds::zero, zero) pixels
/// @param[in]  workspace  >= distance_transform_workspace_bytes(W, H) bytes, any alignment; clobbered
/// @param[out] out_sq     W x H squared distances (+inf when there is no seed)
/// @param[out] nearest    optional W x H: index y*W + x of a nearest seed (-1 when none); pass {} to skip
/// @param[in]  seeds      which pixels are seeds
/// @return ok, bad_view, size_mismatch, workspace_too_small (outputs untouched unless ok)
inline dt_status distance_transform_sq(mask_view mask, std::span<std::byte> workspace, mutable_float_view out_sq,
                                       mutable_index_view nearest = {}, dt_seeds seeds = dt_seeds::nonzero) noexcept {
    if (!mask.is_valid()) return dt_status::bad_view;
    const dt_status st = detail::edt_check(mask.width, mask.height, workspace.size(), out_sq, nearest);
    if (st != dt_status::ok || mask.empty()) return st;
    constexpr float inf = std::numeric_limits<float>::infinity();
    const bool nonzero = seeds == dt_seeds::nonzero;
    for (int y = 0; y < mask.height; ++y) {
        const std::uint8_t* m = mask.row(y);
        float* o = out_sq.row(y);
        for (int x = 0; x < mask.width; ++x) o[x] = ((m[x] != 0) == nonzero) ? 0.0f : inf;
    }
    detail::edt_passes(detail::edt_carve(workspace, mask.width), out_sq, nearest);
    return dt_status::ok;
}

/// Euclidean distance of every pixel to the nearest seed of a mask (sqrt of distance_transform_sq).
/// Parameters and statuses as distance_transform_sq; `out` receives distances.
inline dt_status distance_transform(mask_view mask, std::span<std::byte> workspace, mutable_float_view out,
                                    mutable_index_view nearest = {}, dt_seeds seeds = dt_seeds::nonzero) noexcept {
    const dt_status st = distance_transform_sq(mask, workspace, out, nearest, seeds);
    if (st == dt_status::ok) detail::edt_sqrt(out);
    return st;
}

/// Squared distance to the nearest of a list of seed points; the image size is out_sq's.
/// @param[in]  seeds      #S points; those outside the image are ignored (duplicates are fine)
/// @param[in]  workspace  >= distance_transform_workspace_bytes(W, H) bytes; clobbered
/// @param[out] out_sq     W x H squared distances (+inf when no seed is inside)
/// @param[out] nearest    optional W x H nearest-seed pixel index y*W + x (-1 when none), {} to skip
/// @return ok, bad_view, size_mismatch, workspace_too_small
inline dt_status distance_transform_sq(std::span<const point2i> seeds, std::span<std::byte> workspace,
                                       mutable_float_view out_sq, mutable_index_view nearest = {}) noexcept {
    const dt_status st = detail::edt_check(out_sq.width, out_sq.height, workspace.size(), out_sq, nearest);
    if (st != dt_status::ok || out_sq.empty()) return st;
    constexpr float inf = std::numeric_limits<float>::infinity();
    for (int y = 0; y < out_sq.height; ++y) {
        float* o = out_sq.row(y);
        for (int x = 0; x < out_sq.width; ++x) o[x] = inf;
    }
    for (const point2i p : seeds)
        if (out_sq.contains(p.x, p.y)) out_sq.at(p.x, p.y) = 0.0f;
    detail::edt_passes(detail::edt_carve(workspace, out_sq.width), out_sq, nearest);
    return dt_status::ok;
}

/// Distance to the nearest of a list of seed points (sqrt of the above).
inline dt_status distance_transform(std::span<const point2i> seeds, std::span<std::byte> workspace, mutable_float_view out,
                                    mutable_index_view nearest = {}) noexcept {
    const dt_status st = distance_transform_sq(seeds, workspace, out, nearest);
    if (st == dt_status::ok) detail::edt_sqrt(out);
    return st;
}

} // namespace silo

#endif // SILO_FEATURES_DISTANCE_TRANSFORM_HPP_INCLUDED
