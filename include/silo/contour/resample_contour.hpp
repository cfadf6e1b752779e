// silo/contour/resample_contour.hpp - N equally spaced points along a closed contour.
//
// What: treats the contour as a closed polygon (last point joined to the
//   first) and places N points at arc lengths 0, P/N, 2P/N, ... (P the
//   perimeter), the first exactly on contour[0], in the contour's own order
//   (so a clockwise trace from the topmost pixel stays clockwise from there).
//   Repeated points (zero-length edges) are harmless.
// Input -> output: #L points (integer pixels or float) -> #N float points,
//   N = out.size().
// Complexity: O(L + N).  Memory: the caller's output only, no allocation;
//   arc lengths are accumulated in double so long contours do not drift.
// Errors: resample_status: empty_input (L == 0, nothing written), bad_count
//   (N == 0).  A contour of zero length (a lone pixel) is not an error: all
//   N points equal contour[0] and the reported perimeter is 0.
#ifndef SILO_CONTOUR_RESAMPLE_CONTOUR_HPP_INCLUDED
#define SILO_CONTOUR_RESAMPLE_CONTOUR_HPP_INCLUDED

#include "silo/base/point.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

namespace silo {

enum class resample_status : std::uint8_t {
    ok = 0,
    empty_input, ///< the contour has no point
    bad_count,   ///< the output asks for zero points
};

constexpr const char* to_string(resample_status s) noexcept {
    switch (s) {
    case resample_status::ok: return "ok";
    case resample_status::empty_input: return "empty_input";
    case resample_status::bad_count: return "bad_count";
    }
    return "unknown";
}

struct resample_result {
    resample_status status = resample_status::ok;
    float perimeter = 0.0f; ///< length of the closed polygon

    constexpr bool ok() const noexcept { return status == resample_status::ok; }
    constexpr explicit operator bool() const noexcept { return ok(); }
};

namespace detail {

template <class P>
resample_result resample_closed(std::span<const P> c, std::span<point2f> out) noexcept {
    resample_result r{};
    const std::size_t n = c.size();
    if (n == 0) {
        r.status = resample_status::empty_input;
        return r;
    }
    if (out.empty()) {
        r.status = resample_status::bad_count;
        return r;
    }
    auto px = [&](std::size_t i) { return static_cast<double>(c[i].x); };
    auto py = [&](std::size_t i) { return static_cast<double>(c[i].y); };
    auto seg = [&](std::size_t i) {
        const std::size_t j = (i + 1 == n) ? 0 : i + 1;
        return std::hypot(px(j) - px(i), py(j) - py(i));
    };
    double perimeter = 0.0;
    for (std::size_t i = 0; i < n; ++i) perimeter += seg(i);
    r.perimeter = static_cast<float>(perimeter);
    if (!(perimeter > 0.0)) {
        for (point2f& q : out) q = point2f{static_cast<float>(px(0)), static_cast<float>(py(0))};
        return r;
    }
    const double step = perimeter / static_cast<double>(out.size());
    std::size_t i = 0;    // current edge c[i] -> c[i+1]
    double acc = 0.0;     // arc length at c[i]
    double len = seg(0);
    for (std::size_t k = 0; k < out.size(); ++k) {
        const double t = step * static_cast<double>(k);
        while (i + 1 < n && acc + len < t) {
            acc += len;
            ++i;
            len = seg(i);
        }
        double u = len > 0.0 ? (t - acc) / len : 0.0;
        u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
        const std::size_t j = (i + 1 == n) ? 0 : i + 1;
        out[k] = point2f{static_cast<float>(px(i) + u * (px(j) - px(i))), static_cast<float>(py(i) + u * (py(j) - py(i)))};
    }
    return r;
}

} // namespace detail

/// Resample a closed pixel contour to out.size() points equally spaced along its arc length.
/// @param[in]  contour  #L points, closed implicitly (last -> first)
/// @param[out] out      #N points, out[0] == contour[0]
/// @return ok (with the perimeter), empty_input, bad_count
inline resample_result resample_contour(std::span<const point2i> contour, std::span<point2f> out) noexcept {
    return detail::resample_closed(contour, out);
}

/// Same for a float contour.
inline resample_result resample_contour(std::span<const point2f> contour, std::span<point2f> out) noexcept {
    return detail::resample_closed(contour, out);
}

} // namespace silo

#endif // SILO_CONTOUR_RESAMPLE_CONTOUR_HPP_INCLUDED
