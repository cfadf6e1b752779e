// silo/features/turning_angle.hpp - the turning-angle trace of a silhouette border (§2.2).
//
// What: resamples a closed contour to N points equally spaced in arc length,
//   from contour[0] (trace_contour() puts the topmost pixel there and runs
//   clockwise), and records the tangent angle at each.  N = trace.size(): 128
//   by default, about 150 in the paper, any 4..turning_angle_max_samples.
// Angles: theta = atan2(dy, dx) in IMAGE coordinates (y down), i.e. from +x
//   turning clockwise on screen.  Tangent i = direction of q[i+k] - q[i-k]
//   (k = tangent_span): exact on a circle, and it smooths the pixel staircase.
//   Unwrapped, each step in (-pi, pi] (a hairpin counts as a clockwise turn),
//   so the trace is continuous and RISES by +2*pi over a clockwise loop.
// Normalisation: arc length is normalised (sample i at s = i/N), so scale and
//   position drop out.
//   The absolute angle is kept by default (theta[0] in (-pi, pi]): gravity
//   makes orientation significant and the paper's metric is deliberately not
//   rotation invariant; subtract_start / subtract_mean zero theta[0] / the mean.
// Distance: turning_distance(a, b) = integral over s in [0,1) of
//   |theta_a - theta_b|, the L1 area between the traces, in radians.
// Complexity: O(L + N).  Memory: N points on the stack (<= 4 KiB), no heap.
// Errors: turning_status (empty_input, bad_count, bad_option, degenerate).
#ifndef SILO_FEATURES_TURNING_ANGLE_HPP_INCLUDED
#define SILO_FEATURES_TURNING_ANGLE_HPP_INCLUDED

#include "silo/base/point.hpp"
#include "silo/contour/resample_contour.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>

namespace silo {

inline constexpr std::size_t turning_angle_default_samples = 128;
inline constexpr std::size_t turning_angle_max_samples = 512;

enum class turning_normalization : std::uint8_t {
    absolute,       ///< keep the absolute tangent angle; theta[0] in (-pi, pi] (rotation sensitive, the default)
    subtract_start, ///< theta[0] == 0
    subtract_mean,  ///< mean(theta) == 0
};

struct turning_angle_options {
    turning_normalization normalization = turning_normalization::absolute;
    int tangent_span = 1; ///< k in q[i+k] - q[i-k]; 1 <= k < N/2
};

enum class turning_status : std::uint8_t {
    ok = 0,
    empty_input, ///< no contour point; trace untouched
    bad_count,   ///< N = trace.size() outside [4, turning_angle_max_samples]; trace untouched
    bad_option,  ///< tangent_span outside [1, N/2); trace untouched
    degenerate,  ///< contour of zero length (a lone pixel): trace set to 0
};

constexpr const char* to_string(turning_status s) noexcept {
    switch (s) {
    case turning_status::ok: return "ok";
    case turning_status::empty_input: return "empty_input";
    case turning_status::bad_count: return "bad_count";
    case turning_status::bad_option: return "bad_option";
    case turning_status::degenerate: return "degenerate";
    }
    return "unknown";
}

namespace detail {

// Into (-pi, pi]: an exact reversal (+-pi) counts as +pi, a clockwise turn, which is the
// only way a clockwise outer border can double back on itself.
inline double wrap_turn(double a) noexcept {
    constexpr double pi = std::numbers::pi;
    while (a > pi) a -= 2.0 * pi;
    while (a <= -pi) a += 2.0 * pi;
    return a;
}

} // namespace detail

/// Turning-angle trace of points that are already equally spaced along a closed contour.
/// @param[in]  samples  #N points (e.g. from resample_contour), closed implicitly
/// @param[out] trace    #N angles in radians (same N)
/// @param[in]  options  normalisation and tangent span
/// @return ok, bad_count (N out of range or #trace != #samples), bad_option
inline turning_status turning_angle_of_samples(std::span<const point2f> samples, std::span<float> trace,
                                               turning_angle_options options = {}) noexcept {
    const std::size_t n = samples.size();
    if (n < 4 || n > turning_angle_max_samples || trace.size() != n) return turning_status::bad_count;
    const int k = options.tangent_span;
    if (k < 1 || static_cast<std::size_t>(k) * 2u >= n) return turning_status::bad_option;
    const std::size_t uk = static_cast<std::size_t>(k);

    double prev_raw = 0.0;
    double theta = 0.0;
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const point2f& a = samples[(i + n - uk) % n];
        const point2f& b = samples[(i + uk) % n];
        double dx = static_cast<double>(b.x) - static_cast<double>(a.x);
        double dy = static_cast<double>(b.y) - static_cast<double>(a.y);
        if (dx == 0.0 && dy == 0.0) { // the tip of a one-pixel spur: fall back to the forward step
            const point2f& c = samples[(i + 1) % n];
            dx = static_cast<double>(c.x) - static_cast<double>(samples[i].x);
            dy = static_cast<double>(c.y) - static_cast<double>(samples[i].y);
        }
        const double raw = (dx == 0.0 && dy == 0.0) ? prev_raw : std::atan2(dy, dx);
        theta = (i == 0) ? raw : theta + detail::wrap_turn(raw - prev_raw);
        prev_raw = raw;
        trace[i] = static_cast<float>(theta);
        sum += theta;
    }
    double shift = 0.0;
    if (options.normalization == turning_normalization::subtract_start) shift = static_cast<double>(trace[0]);
    if (options.normalization == turning_normalization::subtract_mean) shift = sum / static_cast<double>(n);
    if (shift != 0.0)
        for (float& t : trace) t = static_cast<float>(static_cast<double>(t) - shift);
    return turning_status::ok;
}

namespace detail {

template <class P>
turning_status turning_angle_impl(std::span<const P> contour, std::span<float> trace, turning_angle_options options) noexcept {
    if (contour.empty()) return turning_status::empty_input;
    const std::size_t n = trace.size();
    if (n < 4 || n > turning_angle_max_samples) return turning_status::bad_count;
    if (options.tangent_span < 1 || static_cast<std::size_t>(options.tangent_span) * 2u >= n) return turning_status::bad_option;
    point2f samples[turning_angle_max_samples];
    const std::span<point2f> q(samples, n);
    const resample_result rs = resample_contour(contour, q);
    if (!(rs.perimeter > 0.0f)) {
        for (float& t : trace) t = 0.0f;
        return turning_status::degenerate;
    }
    return turning_angle_of_samples(q, trace, options);
}

} // namespace detail

/// Turning-angle trace of a closed pixel contour (e.g. trace_contour's output).
/// @param[in]  contour  #L points, clockwise from the topmost point for the paper's convention
/// @param[out] trace    #N angles in radians, N in [4, turning_angle_max_samples], 128 recommended
/// @param[in]  options  normalisation and tangent span
/// @return ok, empty_input, bad_count, bad_option, degenerate
inline turning_status turning_angle(std::span<const point2i> contour, std::span<float> trace,
                                    turning_angle_options options = {}) noexcept {
    return detail::turning_angle_impl(contour, trace, options);
}

/// Same for a float contour.
inline turning_status turning_angle(std::span<const point2f> contour, std::span<float> trace,
                                    turning_angle_options options = {}) noexcept {
    return detail::turning_angle_impl(contour, trace, options);
}

/// L1 area between two traces of equal length N: (1/N) * sum |a[i] - b[i]|, in radians
/// (the traces are functions of normalised arc length s in [0, 1)).
/// @param[in] a, b  #N angles each
/// @return the distance; +infinity when the lengths differ or are zero (so it ranks last)
inline float turning_distance(std::span<const float> a, std::span<const float> b) noexcept {
    if (a.size() != b.size() || a.empty()) return std::numeric_limits<float>::infinity();
    double s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) s += std::fabs(static_cast<double>(a[i]) - static_cast<double>(b[i]));
    return static_cast<float>(s / static_cast<double>(a.size()));
}

} // namespace silo

#endif // SILO_FEATURES_TURNING_ANGLE_HPP_INCLUDED
