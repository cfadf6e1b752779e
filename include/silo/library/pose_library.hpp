// silo/library/pose_library.hpp - the silhouette library inside a .silo file.
//
// What: the sections a library stores (docs/silo-file-format.md, "Sections")
//   and `pose_library_view`, which checks their meaning after the container
//   has been validated (silo_file.hpp) and then hands out in-place spans:
//     LHDR  1 library_header          counts and build settings
//     POSE  P pose_record             38 parameters (yaw 0) + source trial/frame
//     VDIR  A*E view_direction        azimuth, elevation of each view of a pose
//     VIEW  P*A*E silhouette_descriptor  pose-major: view v shows pose v / (A*E)
//     META  JSON text                 human-readable provenance (not needed to track)
//     NBRS  optional                  nearest poses of each pose (pose_neighbours.hpp);
//                                     files without it load, with an empty table
// Input -> output: a validated silo_file_view -> a view over its records.
// Memory: none; the spans point into the mapped file.
// Errors: library_error {status, message}; nothing is read before the checks.
#pragma once

#include "silo/features/silhouette_descriptor.hpp"
#include "silo/library/pose_neighbours.hpp"
#include "silo/library/silo_file.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace silo {

inline constexpr std::uint32_t tag_library_header = silo_tag("LHDR");
inline constexpr std::uint32_t tag_poses = silo_tag("POSE");
inline constexpr std::uint32_t tag_view_directions = silo_tag("VDIR");
inline constexpr std::uint32_t tag_views = silo_tag("VIEW");
inline constexpr std::uint32_t tag_metadata = silo_tag("META");

inline constexpr std::uint32_t library_parameter_count = 38;

struct library_header {
    std::uint32_t pose_count = 0;
    std::uint32_t views_per_pose = 0;
    std::uint32_t view_count = 0;      ///< pose_count * views_per_pose
    std::uint32_t trial_count = 0;
    std::uint32_t parameter_count = library_parameter_count;
    std::uint32_t descriptor_bytes = sizeof(silhouette_descriptor);
    std::uint32_t turning_samples = descriptor_turning_samples;
    std::uint32_t border_points = descriptor_border_points;
    float render_height_px = 0;        ///< height of the standard figure in the renders
    float prune_threshold_m = 0;       ///< pose pruning threshold used when building
    std::uint32_t shape = 0;           ///< body_shape the views were rendered with
    std::uint32_t reserved[5] = {};
};
static_assert(sizeof(library_header) == 64);

struct pose_record {
    float parameters[library_parameter_count]; ///< pose_vector with torso yaw 0 and no image mapping
    std::uint32_t trial = 0;                   ///< index into META's trial list
    std::uint32_t frame = 0;                   ///< frame of that trial
};
static_assert(sizeof(pose_record) == 160);

struct view_direction {
    float azimuth = 0;   ///< radians (ortho_camera::azimuth)
    float elevation = 0; ///< radians
};
static_assert(sizeof(view_direction) == 8);

enum class library_status : std::uint8_t { ok = 0, missing_section, bad_header, count_mismatch, bad_record, bad_neighbours };

struct library_error {
    library_status status = library_status::ok;
    const char* message = "ok";
    std::uint64_t offset = 0; ///< file byte offset of the bad field, when known (0 otherwise)
    explicit operator bool() const noexcept { return status != library_status::ok; }
};

class pose_library_view {
public:
    /// Check the library sections of an already validated file.
    static library_error open(const silo_file_view& file, pose_library_view& out) noexcept {
        out = pose_library_view{};
        const silo_section h = file.find(tag_library_header);
        const silo_section p = file.find(tag_poses);
        const silo_section d = file.find(tag_view_directions);
        const silo_section v = file.find(tag_views);
        if (!h || !p || !d || !v) return {library_status::missing_section, "a library section (LHDR, POSE, VDIR, VIEW) is missing"};
        const auto hs = h.as<library_header>();
        if (hs.size() != 1) return {library_status::bad_header, "LHDR must hold one 64-byte header"};
        const library_header& hd = hs[0];
        if (hd.parameter_count != library_parameter_count || hd.descriptor_bytes != sizeof(silhouette_descriptor) ||
            hd.turning_samples != descriptor_turning_samples || hd.border_points != descriptor_border_points)
            return {library_status::bad_header, "library layout (parameters or descriptor size) not supported"};
        if (hd.views_per_pose == 0 || std::uint64_t(hd.pose_count) * hd.views_per_pose != hd.view_count)
            return {library_status::count_mismatch, "view_count is not pose_count x views_per_pose"};
        const auto poses = p.as<pose_record>();
        const auto dirs = d.as<view_direction>();
        const auto views = v.as<silhouette_descriptor>();
        if (poses.size() != hd.pose_count || p.count != hd.pose_count)
            return {library_status::count_mismatch, "POSE does not hold pose_count records of 160 bytes"};
        if (dirs.size() != hd.views_per_pose) return {library_status::count_mismatch, "VDIR does not hold views_per_pose records"};
        if (views.size() != hd.view_count) return {library_status::count_mismatch, "VIEW does not hold view_count records of 248 bytes"};
        for (const pose_record& r : poses) {
            if (hd.trial_count && r.trial >= hd.trial_count) return {library_status::bad_record, "pose names a trial past trial_count"};
            for (float x : r.parameters)
                if (!std::isfinite(x)) return {library_status::bad_record, "pose parameter is not finite"};
        }
        for (const view_direction& vd : dirs)
            if (!std::isfinite(vd.azimuth) || !std::isfinite(vd.elevation))
                return {library_status::bad_record, "view direction is not finite"};
        pose_neighbour_table nbrs;
        if (const silo_section n = file.find(tag_pose_neighbours)) {
            if (const pose_neighbour_error e = pose_neighbour_table::open(n, hd.pose_count, nbrs))
                return {library_status::bad_neighbours, e.message, n.offset + e.offset};
        }
        out.header_ = &hd;
        out.neighbours_ = nbrs;
        out.poses_ = poses;
        out.directions_ = dirs;
        out.views_ = views;
        const silo_section m = file.find(tag_metadata);
        if (m) out.metadata_ = {reinterpret_cast<const char*>(m.data), static_cast<std::size_t>(m.size)};
        return {};
    }

    bool empty() const noexcept { return header_ == nullptr; }
    const library_header& header() const noexcept { return *header_; }
    std::span<const pose_record> poses() const noexcept { return poses_; }
    std::span<const view_direction> directions() const noexcept { return directions_; }
    std::span<const silhouette_descriptor> views() const noexcept { return views_; }
    std::string_view metadata() const noexcept { return metadata_; }
    /// Nearest poses of each pose; empty() when the file has no NBRS section.
    const pose_neighbour_table& neighbours() const noexcept { return neighbours_; }

    std::uint32_t views_per_pose() const noexcept { return header_ ? header_->views_per_pose : 0; }
    /// Pose shown by view v, and the view's direction.
    std::uint32_t pose_of_view(std::size_t v) const noexcept { return static_cast<std::uint32_t>(v / header_->views_per_pose); }
    const view_direction& direction_of_view(std::size_t v) const noexcept { return directions_[v % header_->views_per_pose]; }

private:
    const library_header* header_ = nullptr;
    std::span<const pose_record> poses_;
    std::span<const view_direction> directions_;
    std::span<const silhouette_descriptor> views_;
    std::string_view metadata_;
    pose_neighbour_table neighbours_;
};

} // namespace silo
