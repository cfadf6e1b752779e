// silo/track/spline_smooth.hpp - temporal smoothing of the chosen poses by
// overlapping quadratic splines (paper §2.4, Fig. 6).
//
// What: every pose parameter theta_j(i) over frames i is modelled as a chain
//   of quadratics, each fitted by least squares to a block of `block_length`
//   frames (default 11) that overlaps the next block by `overlap` frames
//   (default 5).  In an overlap the two quadratics are blended with weights
//   that ramp linearly across it, so the result is continuous.  The last
//   block is aligned to the clip's end; a clip shorter than one block gets
//   one quadratic (or is copied if it has fewer than 3 frames).
//   The block coefficients are exposed because refinement (§2.4, Eq. 6)
//   optimises them directly: fit_spline_blocks -> adjust -> evaluate.
// Input -> output: n frames x d parameters (row-major) -> the same, smoothed.
//   Angles must be continuous: unwrap periodic ones first (unwrap_angles).
// Complexity: O(n * d).  Memory: caller buffers only (coefficients:
//   spline_coefficient_count(n, d, options) doubles).  Errors: status codes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>

namespace silo {

struct spline_options {
    std::size_t block_length = 11; ///< frames per quadratic (>= 3)
    std::size_t overlap = 5;       ///< frames shared by neighbouring blocks (< block_length)
};

enum class spline_status : std::uint8_t { ok = 0, bad_options, buffer_too_small };

/// Number of blocks for n frames.
constexpr std::size_t spline_block_count(std::size_t n, const spline_options& o = {}) noexcept {
    if (n == 0) return 0;
    if (n <= o.block_length) return 1;
    const std::size_t step = o.block_length - o.overlap;
    return 1 + (n - o.block_length + step - 1) / step;
}

/// First frame of block b (the last block ends at the last frame).
constexpr std::size_t spline_block_start(std::size_t b, std::size_t n, const spline_options& o = {}) noexcept {
    if (n <= o.block_length) return 0;
    const std::size_t step = o.block_length - o.overlap;
    return std::min(b * step, n - o.block_length);
}

/// Frames in block b.
constexpr std::size_t spline_block_size(std::size_t n, const spline_options& o = {}) noexcept {
    return std::min(n, o.block_length);
}

/// Doubles needed for the coefficients of n frames x d parameters (3 per block and parameter).
constexpr std::size_t spline_coefficient_count(std::size_t n, std::size_t d, const spline_options& o = {}) noexcept {
    return spline_block_count(n, o) * 3 * d;
}

/// Least-squares quadratic per block and parameter: coefficient (b, k, j) at [(b * 3 + k) * d + j]
/// of value = c0 + c1 * t + c2 * t^2, t = frame - centre of the block.
/// @param[in]  values  n x d, row-major
/// @param[out] coeffs  spline_coefficient_count(n, d) doubles
inline spline_status fit_spline_blocks(std::span<const double> values, std::size_t n, std::size_t d,
                                       std::span<double> coeffs, const spline_options& o = {}) noexcept {
    if (o.block_length < 3 || o.overlap >= o.block_length) return spline_status::bad_options;
    if (values.size() < n * d || coeffs.size() < spline_coefficient_count(n, d, o)) return spline_status::buffer_too_small;
    const std::size_t blocks = spline_block_count(n, o);
    const std::size_t len = spline_block_size(n, o);
    // Normal equations of sum over t of (c0 + c1 t + c2 t^2 - y)^2 with centred t: the odd moments
    // vanish, so c1 decouples from (c0, c2).
    const double centre = 0.5 * static_cast<double>(len - 1);
    double s2 = 0, s4 = 0;
    for (std::size_t i = 0; i < len; ++i) {
        const double t = static_cast<double>(i) - centre;
        s2 += t * t;
        s4 += t * t * t * t;
    }
    const double s0 = static_cast<double>(len);
    const double det = s0 * s4 - s2 * s2;
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::size_t start = spline_block_start(b, n, o);
        for (std::size_t j = 0; j < d; ++j) {
            double y0 = 0, y1 = 0, y2 = 0;
            for (std::size_t i = 0; i < len; ++i) {
                const double t = static_cast<double>(i) - centre;
                const double y = values[(start + i) * d + j];
                y0 += y;
                y1 += t * y;
                y2 += t * t * y;
            }
            double c0 = y0 / s0, c1 = 0, c2 = 0;
            if (len >= 3 && det > 0) {
                c0 = (s4 * y0 - s2 * y2) / det;
                c2 = (s0 * y2 - s2 * y0) / det;
                c1 = y1 / s2;
            } else if (len == 2) {
                c1 = y1 / s2;
            }
            coeffs[(b * 3 + 0) * d + j] = c0;
            coeffs[(b * 3 + 1) * d + j] = c1;
            coeffs[(b * 3 + 2) * d + j] = c2;
        }
    }
    return spline_status::ok;
}

/// Evaluate the blended splines at one frame f (< n).  @param[out] row  d values
/// Only the (at most three) blocks that cover f are visited, so refinement can re-evaluate
/// one block's frames cheaply.
inline void evaluate_spline_frame(std::span<const double> coeffs, std::size_t n, std::size_t d, std::size_t f,
                                  double* row, const spline_options& o = {}) noexcept {
    const std::size_t blocks = spline_block_count(n, o);
    const std::size_t len = spline_block_size(n, o);
    const std::size_t step = o.block_length - o.overlap;
    const double centre = 0.5 * static_cast<double>(len - 1);
    for (std::size_t j = 0; j < d; ++j) row[j] = 0.0;
    double wsum = 0;
    // Blocks b with start(b) <= f < start(b) + len; start(b) = b * step except the last.
    const std::size_t b_lo = f + 1 > len ? (f + 1 - len) / step : 0;
    for (std::size_t b = b_lo; b < blocks; ++b) {
        const std::size_t start = spline_block_start(b, n, o);
        if (start > f) break;
        if (f >= start + len) continue;
        const std::size_t i = f - start;
        // The last block may overlap its predecessor by more than `overlap` frames:
        // ramp over the actual overlap so the blend stays continuous.
        std::size_t ov_prev = o.overlap;
        if (b > 0) {
            const std::size_t prev_end = spline_block_start(b - 1, n, o) + len;
            ov_prev = prev_end > start ? prev_end - start : 0;
        }
        std::size_t ov_next = o.overlap;
        if (b + 1 < blocks) {
            const std::size_t next_start = spline_block_start(b + 1, n, o);
            ov_next = start + len > next_start ? start + len - next_start : 0;
        }
        double w = 1.0;
        if (b > 0) w = std::min(w, static_cast<double>(i + 1) / static_cast<double>(ov_prev + 1));
        if (b + 1 < blocks) w = std::min(w, static_cast<double>(len - i) / static_cast<double>(ov_next + 1));
        const double t = static_cast<double>(i) - centre;
        for (std::size_t j = 0; j < d; ++j) {
            const double v = coeffs[(b * 3 + 0) * d + j] + t * (coeffs[(b * 3 + 1) * d + j] + t * coeffs[(b * 3 + 2) * d + j]);
            row[j] += w * v;
        }
        wsum += w;
    }
    if (wsum > 0)
        for (std::size_t j = 0; j < d; ++j) row[j] /= wsum;
}

/// Evaluate the blended splines.  @param[out] out  n x d, row-major
inline spline_status evaluate_spline_blocks(std::span<const double> coeffs, std::size_t n, std::size_t d,
                                            std::span<double> out, const spline_options& o = {}) noexcept {
    if (o.block_length < 3 || o.overlap >= o.block_length) return spline_status::bad_options;
    if (out.size() < n * d || coeffs.size() < spline_coefficient_count(n, d, o)) return spline_status::buffer_too_small;
    for (std::size_t f = 0; f < n; ++f) evaluate_spline_frame(coeffs, n, d, f, out.data() + f * d, o);
    return spline_status::ok;
}

/// Fit and evaluate in one call.  @param[in] coeffs_scratch spline_coefficient_count(n, d) doubles
inline spline_status smooth_spline(std::span<const double> values, std::size_t n, std::size_t d,
                                   std::span<double> coeffs_scratch, std::span<double> out,
                                   const spline_options& o = {}) noexcept {
    if (n < 3) {
        if (out.size() < n * d || values.size() < n * d) return spline_status::buffer_too_small;
        std::copy(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n * d), out.begin());
        return spline_status::ok;
    }
    const spline_status s = fit_spline_blocks(values, n, d, coeffs_scratch, o);
    if (s != spline_status::ok) return s;
    return evaluate_spline_blocks(coeffs_scratch, n, d, out, o);
}

/// Make column j of an n x d array continuous where it is an angle (radians) that wraps at +-pi.
inline void unwrap_angles(std::span<double> values, std::size_t n, std::size_t d, std::size_t j) noexcept {
    constexpr double two_pi = 2.0 * std::numbers::pi;
    for (std::size_t f = 1; f < n; ++f) {
        const double prev = values[(f - 1) * d + j];
        double& v = values[f * d + j];
        v -= two_pi * std::round((v - prev) / two_pi);
    }
}

} // namespace silo
