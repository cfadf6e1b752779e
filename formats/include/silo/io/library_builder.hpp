// silo/io/library_builder.hpp - build a silhouette library from motion capture
// (paper §2.2): retarget every frame onto the body model, prune redundant
// poses, render each kept pose from many directions, describe each view, and
// write the .silo file (include/silo/library/pose_library.hpp).
//
// Pruning: a pose is kept only if, for every pose already kept, some point of
//   interest (the 20 part endpoints, pelvis-centred, torso yaw removed, on the
//   standard 1.75 m figure) differs by more than `prune_threshold_m`.  Trials
//   are visited in the order given and frames in time order.
// Views: `azimuth_count` azimuths evenly spaced from 0 (36 = 10 degree steps)
//   times each elevation; the standard figure is rendered `render_height_px`
//   tall by parallel projection.
// Threads: rendering and describing run on `threads` workers (0 = all cores).
// Memory: allocates (a tool-side builder); the output file is read in place.
// Errors: false with a message naming the file and what was wrong.
#pragma once

#include "silo/body/body_shapes.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/features/silhouette_descriptor.hpp"
#include "silo/library/pose_library.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace silo::io {

struct library_build_options {
    double prune_threshold_m = 0.05;
    int azimuth_count = 36;
    std::vector<double> elevations_deg = {0.0};
    double render_height_px = 128.0;
    silo::body_shape shape = silo::body_shape::normal;
    unsigned threads = 0;
    std::string asf_path; ///< skeleton for AMC inputs that have none beside them
    /// Called now and then with (stage, done, total); stage is "reading", "pruning" or "rendering".
    std::function<void(const char*, std::size_t, std::size_t)> progress;
};

struct library_trial_stats {
    std::string file;
    std::size_t frames = 0;
    std::size_t poses_kept = 0;
};

struct built_library {
    silo::library_header header{};
    std::vector<silo::pose_record> poses;
    std::vector<silo::view_direction> directions;
    std::vector<silo::silhouette_descriptor> views;
    std::vector<library_trial_stats> trials;
    std::size_t clipped_views = 0; ///< views whose silhouette touched the render border
    std::size_t empty_views = 0;
    double seconds_reading = 0, seconds_pruning = 0, seconds_rendering = 0;
    unsigned threads_used = 0;
};

/// Render one pose from one direction and describe it (the builder's inner step, exposed for tests
/// and for the renderer tool).  @return false if the silhouette was empty
bool describe_library_view(const silo::pose_vector& pose, const silo::view_direction& dir, const library_build_options& o,
                           silo::silhouette_descriptor& out, bool* clipped = nullptr);

/// Build the library from mocap files (BVH, or AMC with their ASF).
bool build_library(const std::vector<std::string>& mocap_files, const library_build_options& options,
                   built_library& out, std::string& error);

/// Frame-to-frame motion of a trial on the standard figure: per frame pair, the largest
/// displacement of any of the 20 points (pelvis-centred, yaw removed), in metres.
struct frame_motion_stats {
    std::string file;
    double fps = 0;
    std::size_t pairs = 0;
    double median_m = 0, p90_m = 0, max_m = 0; ///< at the file's frame rate
};

/// Measure frame_motion_stats for each file (the data behind the default prune threshold).
bool measure_frame_motion(const std::vector<std::string>& mocap_files, const library_build_options& options,
                          std::vector<frame_motion_stats>& out, std::string& error);

/// The .silo bytes of a built library (with a META JSON section describing it).
std::vector<unsigned char> serialize_library(const built_library& lib, const library_build_options& options);

} // namespace silo::io
