// silo/contour/normalize_contour.hpp - position and scale of a figure's contour.
//
// What: measures a closed contour (signed area, area centroid, bounding box)
//   and maps it into a normal frame: origin at the centroid, unit = the
//   figure's height, so a library silhouette rendered at one scale and an
//   observed one at another can be overlaid (chamfer) or compared.  The
//   inverse map puts normalised library points back into an image.
// Sign convention: signed_area() is the shoelace area in image coordinates
//   (y down); it is POSITIVE for a contour that runs clockwise on screen,
//   which is what trace_contour() produces.
// Input -> output: #L points (int or float) -> numbers / a contour_frame;
//   #L points -> #L normalised points.
// Complexity: O(L).  Memory: no allocation; sums in double.
// Errors: none.  Degenerate input is given a usable answer: the centroid of a
//   zero-area contour is the mean of its points, the scale of a zero-height
//   one is its width, then 1; an empty contour gives the identity frame.
#ifndef SILO_CONTOUR_NORMALIZE_CONTOUR_HPP_INCLUDED
#define SILO_CONTOUR_NORMALIZE_CONTOUR_HPP_INCLUDED

#include "silo/base/point.hpp"

#include <cmath>
#include <cstddef>
#include <span>

namespace silo {

struct box2f {
    float min_x = 0.0f, min_y = 0.0f, max_x = 0.0f, max_y = 0.0f;
    constexpr float width() const noexcept { return max_x - min_x; }
    constexpr float height() const noexcept { return max_y - min_y; }
};

/// A similarity without rotation: normalised = (p - origin) / scale.
struct contour_frame {
    point2f origin{};
    float scale = 1.0f; ///< image units per normalised unit (the figure's height), > 0

    constexpr point2f to_normalized(point2f p) const noexcept { return {(p.x - origin.x) / scale, (p.y - origin.y) / scale}; }
    constexpr point2f from_normalized(point2f q) const noexcept { return {q.x * scale + origin.x, q.y * scale + origin.y}; }
};

namespace detail {

template <class P>
double signed_area_of(std::span<const P> c) noexcept {
    const std::size_t n = c.size();
    double twice = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const P& a = c[i];
        const P& b = c[i + 1 == n ? 0 : i + 1];
        twice += static_cast<double>(a.x) * static_cast<double>(b.y) - static_cast<double>(b.x) * static_cast<double>(a.y);
    }
    return 0.5 * twice;
}

template <class P>
point2f centroid_of(std::span<const P> c) noexcept {
    const std::size_t n = c.size();
    if (n == 0) return {};
    double a2 = 0.0, cx = 0.0, cy = 0.0, mx = 0.0, my = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double ax = static_cast<double>(c[i].x), ay = static_cast<double>(c[i].y);
        const std::size_t j = i + 1 == n ? 0 : i + 1;
        const double bx = static_cast<double>(c[j].x), by = static_cast<double>(c[j].y);
        const double cr = ax * by - bx * ay;
        a2 += cr;
        cx += (ax + bx) * cr;
        cy += (ay + by) * cr;
        mx += ax;
        my += ay;
    }
    // A zero-area polygon (a line, a point) has no area centroid: use the vertex mean.
    if (std::fabs(a2) < 1e-9) return {static_cast<float>(mx / static_cast<double>(n)), static_cast<float>(my / static_cast<double>(n))};
    return {static_cast<float>(cx / (3.0 * a2)), static_cast<float>(cy / (3.0 * a2))};
}

template <class P>
box2f bounds_of(std::span<const P> c) noexcept {
    if (c.empty()) return {};
    box2f b{static_cast<float>(c[0].x), static_cast<float>(c[0].y), static_cast<float>(c[0].x), static_cast<float>(c[0].y)};
    for (const P& p : c) {
        const float x = static_cast<float>(p.x), y = static_cast<float>(p.y);
        b.min_x = x < b.min_x ? x : b.min_x;
        b.max_x = x > b.max_x ? x : b.max_x;
        b.min_y = y < b.min_y ? y : b.min_y;
        b.max_y = y > b.max_y ? y : b.max_y;
    }
    return b;
}

template <class P>
contour_frame frame_of(std::span<const P> c) noexcept {
    contour_frame f{};
    if (c.empty()) return f;
    f.origin = centroid_of(c);
    const box2f b = bounds_of(c);
    f.scale = b.height() > 0.0f ? b.height() : (b.width() > 0.0f ? b.width() : 1.0f);
    return f;
}

template <class P>
std::size_t map_points(std::span<const P> in, std::span<point2f> out, contour_frame f, bool forward) noexcept {
    const std::size_t n = in.size() < out.size() ? in.size() : out.size();
    for (std::size_t i = 0; i < n; ++i) {
        const point2f p{static_cast<float>(in[i].x), static_cast<float>(in[i].y)};
        out[i] = forward ? f.to_normalized(p) : f.from_normalized(p);
    }
    return n;
}

} // namespace detail

/// Shoelace area of the closed polygon; > 0 when it runs clockwise on screen (image coordinates).
/// @param[in] contour  #L points, closed implicitly
inline double signed_area(std::span<const point2i> contour) noexcept { return detail::signed_area_of(contour); }
inline double signed_area(std::span<const point2f> contour) noexcept { return detail::signed_area_of(contour); }

/// Area centroid of the closed polygon (the vertex mean when its area is zero; {0,0} when empty).
inline point2f contour_centroid(std::span<const point2i> contour) noexcept { return detail::centroid_of(contour); }
inline point2f contour_centroid(std::span<const point2f> contour) noexcept { return detail::centroid_of(contour); }

/// Axis-aligned bounds of the points (all zero when empty).
inline box2f contour_bounds(std::span<const point2i> contour) noexcept { return detail::bounds_of(contour); }
inline box2f contour_bounds(std::span<const point2f> contour) noexcept { return detail::bounds_of(contour); }

/// The normal frame of a figure: origin = area centroid, scale = bounding-box height
/// (its width when the height is 0, else 1).
inline contour_frame measure_contour_frame(std::span<const point2i> contour) noexcept { return detail::frame_of(contour); }
inline contour_frame measure_contour_frame(std::span<const point2f> contour) noexcept { return detail::frame_of(contour); }

/// out[i] = frame.to_normalized(in[i]).
/// @param[in]  in     #L points
/// @param[in]  frame  usually measure_contour_frame(in)
/// @param[out] out    #L (or fewer) points; may alias `in` when both are point2f
/// @return the number written, min(#in, #out)
inline std::size_t normalize_contour(std::span<const point2i> in, contour_frame frame, std::span<point2f> out) noexcept {
    return detail::map_points(in, out, frame, true);
}
inline std::size_t normalize_contour(std::span<const point2f> in, contour_frame frame, std::span<point2f> out) noexcept {
    return detail::map_points(in, out, frame, true);
}

/// out[i] = frame.from_normalized(in[i]): put a normalised contour into an image frame.
/// @return the number written, min(#in, #out)
inline std::size_t denormalize_contour(std::span<const point2f> in, contour_frame frame, std::span<point2f> out) noexcept {
    return detail::map_points(in, out, frame, false);
}

} // namespace silo

#endif // SILO_CONTOUR_NORMALIZE_CONTOUR_HPP_INCLUDED
