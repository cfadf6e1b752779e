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
// Neighbours: for every kept pose, up to `neighbours` nearest other poses within
//   `neighbour_threshold_m` (RMS of the 20 points, the pruning's points), written
//   as the NBRS section (silo/library/pose_neighbours.hpp) for the restricted
//   search.  Exact; rotated to principal axes and swept along the first one so
//   that only poses inside the radius on that axis are compared, each with a
//   partial distance that stops at the current bound (find_pose_neighbours).
// Threads: rendering, describing and the neighbour search run on `threads`
//   workers (0 = all cores).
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
    unsigned neighbours = 128;           ///< K of the NBRS table (0: no table; 128 x 4 bytes a pose, BENCHMARKS.md)
    double neighbour_threshold_m = 0.15; ///< largest RMS distance of a neighbour (metres)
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
    silo::pose_neighbour_header neighbour_header{}; ///< max_neighbours 0: no NBRS table
    std::vector<std::uint32_t> neighbour_rows;      ///< pose_count x (1 + K), the NBRS layout
    std::size_t clipped_views = 0; ///< views whose silhouette touched the render border
    std::size_t empty_views = 0;
    double seconds_reading = 0, seconds_pruning = 0, seconds_rendering = 0, seconds_neighbours = 0;
    unsigned threads_used = 0;
};

/// Render one pose from one direction and describe it (the builder's inner step, exposed for tests
/// and for the renderer tool).  @return false if the silhouette was empty
bool describe_library_view(const silo::pose_vector& pose, const silo::view_direction& dir, const library_build_options& o,
                           silo::silhouette_descriptor& out, bool* clipped = nullptr);

/// Build the library from mocap files (BVH, or AMC with their ASF).
bool build_library(const std::vector<std::string>& mocap_files, const library_build_options& options,
                   built_library& out, std::string& error);

/// Nearest neighbours of `n` points of `dims` floats each (row-major, Euclidean distance):
/// per point, up to `k` others within `radius`, nearest first (ties: smaller index first),
/// in the NBRS row layout (count, indices, 0xFFFFFFFF padding).  Exact; `threads` 0 = all cores.
/// `comparisons` (optional) gets the number of pairs whose distance was (partly) computed.
void find_pose_neighbours(const std::vector<float>& points, std::size_t n, std::size_t dims, std::uint32_t k, double radius,
                          unsigned threads, std::vector<std::uint32_t>& rows, std::uint64_t* comparisons = nullptr);

/// The NBRS feature of a library pose: its 20 points (yaw removed, pelvis at the origin, metres)
/// divided by sqrt(20), so that the Euclidean distance of two features is the points' RMS distance.
void pose_neighbour_feature(const silo::pose_record& pose, float out[60]);

/// Fill lib.neighbour_header / neighbour_rows from lib.poses (build_library calls it).
void build_pose_neighbours(built_library& lib, const library_build_options& options);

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
