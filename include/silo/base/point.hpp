// silo/base/point.hpp - the two plain point types of the silhouette stages.
//
// What: `point2i` is an integer pixel position (a traced border pixel),
//   `point2f` a sub-pixel position (a resampled or normalised contour point).
//   Both are in image coordinates: x to the right, y down, pixel (x, y) has
//   its centre at (x, y) (not at x + 0.5).
// Input -> output: plain aggregates, trivially copyable, so they can live in
//   caller buffers, fixed_vector storage and memory-mapped library files.
// Complexity: O(1).  Memory: 8 bytes each, no allocation.
// Errors: none.  Eigen is deliberately not used here: these go into spans and
//   binary files, and a 2-int aggregate has a layout that never changes.
#ifndef SILO_BASE_POINT_HPP_INCLUDED
#define SILO_BASE_POINT_HPP_INCLUDED

#include <cstdint>

namespace silo {

struct point2i {
    std::int32_t x = 0;
    std::int32_t y = 0;
    friend constexpr bool operator==(point2i, point2i) noexcept = default;
};

struct point2f {
    float x = 0.0f;
    float y = 0.0f;
    friend constexpr bool operator==(point2f, point2f) noexcept = default;
};

constexpr point2f to_point2f(point2i p) noexcept { return {static_cast<float>(p.x), static_cast<float>(p.y)}; }

} // namespace silo

#endif // SILO_BASE_POINT_HPP_INCLUDED
