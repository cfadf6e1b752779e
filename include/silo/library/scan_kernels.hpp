// silo/library/scan_kernels.hpp - the two inner loops of a library scan, over
// runs of stored views (paper §2.2: turning-angle distance and one-way chamfer).
//
// What:
//   * turning_sad_batch: for each view, the sum of absolute differences of its
//     128 quantised turning samples and the query's (turning_distance_q() times
//     128 / step), as a 16-bit integer (max 128 * 255 = 32640);
//   * border_chamfer_batch: for each view, the sum over its 56 border points of
//     a 256 x 256 byte grid at (x + 128, y + 128): with the grid holding the
//     distance transform of the observed border in the same normalised units
//     (1/200 of the silhouette height), this is Eq. 1's one-way chamfer from the
//     library border into the observation (max 56 * 255 = 14280).
// Both write plain integers so ranks can be taken by counting (lookup.hpp).
// Input -> output: `count` consecutive descriptors -> `count` uint16 scores.
// Memory: none.  Complexity: O(count * 128) and O(count * 56) byte operations.
// Errors: none (the caller checks sizes).
#pragma once

#include "silo/features/silhouette_descriptor.hpp"

#include <cstddef>
#include <cstdint>

namespace silo {

inline constexpr std::size_t chamfer_grid_side = 256;
inline constexpr std::size_t chamfer_grid_bytes = chamfer_grid_side * chamfer_grid_side;

/// Portable reference: turning SAD of each view against `query` (128 bytes).
inline void turning_sad_batch(const silhouette_descriptor* views, std::size_t count, const std::uint8_t* query,
                              std::uint16_t* out) noexcept {
    for (std::size_t v = 0; v < count; ++v) {
        const std::uint8_t* t = views[v].turning;
        unsigned sum = 0;
        for (std::size_t i = 0; i < descriptor_turning_samples; ++i)
            sum += static_cast<unsigned>(t[i] > query[i] ? t[i] - query[i] : query[i] - t[i]);
        out[v] = static_cast<std::uint16_t>(sum);
    }
}

/// Portable reference: sum of grid[(y + 128) * 256 + (x + 128)] over each view's border points.
inline void border_chamfer_batch(const silhouette_descriptor* views, std::size_t count, const std::uint8_t* grid,
                                 std::uint16_t* out) noexcept {
    for (std::size_t v = 0; v < count; ++v) {
        const auto& b = views[v].border;
        unsigned sum = 0;
        for (std::size_t i = 0; i < descriptor_border_points; ++i) {
            const unsigned x = static_cast<unsigned>(static_cast<int>(b[i][0]) + 128);
            const unsigned y = static_cast<unsigned>(static_cast<int>(b[i][1]) + 128);
            sum += grid[y * chamfer_grid_side + x];
        }
        out[v] = static_cast<std::uint16_t>(sum);
    }
}

} // namespace silo
