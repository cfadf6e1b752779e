// silo/library/pose_neighbours.hpp - the optional NBRS section of a library:
// for every pose, its nearest other poses (paper §2.2, the tables behind the
// restricted search of Fig. 5).
//
// What: NBRS is an unstructured section (stride 0, count = pose_count) that
//   holds a 16-byte `pose_neighbour_header` and then pose_count rows of
//   (1 + max_neighbours) u32: the row's neighbour count n <= max_neighbours,
//   then n pose indices, nearest first, then 0xFFFFFFFF in the unused slots.
//   Fixed-width rows so that a pose's row is found in O(1), in place.
//   Distance (`pose_distance_kind::rms_points`): RMS over the 20 points of
//   interest of the standard figure, pelvis at the origin, torso yaw removed
//   (the library's poses have yaw 0; the azimuth of a view adds it back).  Two
//   poses close under it have close silhouettes from the same direction.
// Input -> output: the NBRS section + pose_count -> a view (or an error with the
//   section-relative byte offset of the bad field).
// Memory: none; spans into the mapped file.  Errors: pose_neighbour_error.
#pragma once

#include "silo/library/silo_file.hpp"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace silo {

inline constexpr std::uint32_t tag_pose_neighbours = silo_tag("NBRS");

/// Largest max_neighbours a table may declare (the restricted search sizes its buffers by it).
inline constexpr std::uint32_t pose_neighbours_capacity = 256;
inline constexpr std::uint32_t pose_neighbour_unused = 0xFFFFFFFFu;

enum class pose_distance_kind : std::uint32_t { rms_points = 1 };

struct pose_neighbour_header {
    std::uint32_t max_neighbours = 0; ///< K: slots per row
    std::uint32_t pose_count = 0;     ///< rows (must equal the library's pose_count)
    float threshold_m = 0;            ///< neighbours are at most this far (metres, RMS of the 20 points)
    std::uint32_t distance = static_cast<std::uint32_t>(pose_distance_kind::rms_points);
};
static_assert(sizeof(pose_neighbour_header) == 16);

struct pose_neighbour_error {
    const char* message = nullptr; ///< null: ok
    std::uint64_t offset = 0;      ///< byte offset of the bad field inside the section
    explicit operator bool() const noexcept { return message != nullptr; }
};

/// Bytes of an NBRS section for `poses` rows of `k` slots.
constexpr std::size_t pose_neighbour_section_bytes(std::size_t poses, std::size_t k) noexcept {
    return sizeof(pose_neighbour_header) + poses * (1 + k) * sizeof(std::uint32_t);
}

class pose_neighbour_table {
public:
    /// Check an NBRS section against the library's pose count; on success `out` views it.
    static pose_neighbour_error open(const silo_section& s, std::uint32_t pose_count, pose_neighbour_table& out) noexcept {
        static_assert(std::endian::native == std::endian::little, "in-place access needs a little-endian host");
        out = pose_neighbour_table{};
        if (s.size < sizeof(pose_neighbour_header)) return {"NBRS is shorter than its 16-byte header", 0};
        if (reinterpret_cast<std::uintptr_t>(s.data) % alignof(std::uint32_t) != 0) return {"NBRS is not 4-byte aligned", 0};
        const auto* h = reinterpret_cast<const pose_neighbour_header*>(s.data);
        if (h->max_neighbours == 0 || h->max_neighbours > pose_neighbours_capacity)
            return {"NBRS max_neighbours is not 1..256", offsetof(pose_neighbour_header, max_neighbours)};
        if (h->pose_count != pose_count || s.count != pose_count)
            return {"NBRS pose_count differs from the library's", offsetof(pose_neighbour_header, pose_count)};
        if (!(h->threshold_m >= 0.0f) || !(h->threshold_m < 1e30f))
            return {"NBRS threshold is not a finite distance >= 0", offsetof(pose_neighbour_header, threshold_m)};
        if (h->distance != static_cast<std::uint32_t>(pose_distance_kind::rms_points))
            return {"NBRS distance kind is not known", offsetof(pose_neighbour_header, distance)};
        if (s.size != pose_neighbour_section_bytes(pose_count, h->max_neighbours))
            return {"NBRS size is not 16 + pose_count x (1 + max_neighbours) x 4 bytes", 0};
        const std::size_t w = 1 + std::size_t(h->max_neighbours);
        const auto* rows = reinterpret_cast<const std::uint32_t*>(s.data + sizeof(pose_neighbour_header));
        for (std::size_t p = 0; p < pose_count; ++p) {
            const std::uint32_t* r = rows + p * w;
            const std::uint64_t at = sizeof(pose_neighbour_header) + p * w * sizeof(std::uint32_t);
            if (r[0] > h->max_neighbours) return {"NBRS row holds more neighbours than max_neighbours", at};
            for (std::size_t i = 1; i < w; ++i) {
                const std::uint64_t ai = at + i * sizeof(std::uint32_t);
                if (i <= r[0]) {
                    if (r[i] >= pose_count) return {"NBRS neighbour index is past pose_count", ai};
                    if (r[i] == p) return {"NBRS lists a pose as its own neighbour", ai};
                } else if (r[i] != pose_neighbour_unused) {
                    return {"NBRS unused neighbour slot is not 0xFFFFFFFF", ai};
                }
            }
        }
        out.header_ = h;
        out.rows_ = rows;
        return {};
    }

    bool empty() const noexcept { return header_ == nullptr; }
    std::uint32_t max_neighbours() const noexcept { return header_ ? header_->max_neighbours : 0; }
    float threshold_m() const noexcept { return header_ ? header_->threshold_m : 0.0f; }
    std::uint32_t pose_count() const noexcept { return header_ ? header_->pose_count : 0; }
    /// The neighbours of pose p, nearest first (p < pose_count()).
    std::span<const std::uint32_t> of(std::size_t p) const noexcept {
        const std::uint32_t* r = rows_ + p * (1 + std::size_t(header_->max_neighbours));
        return {r + 1, r[0]};
    }

private:
    const pose_neighbour_header* header_ = nullptr;
    const std::uint32_t* rows_ = nullptr;
};

} // namespace silo
