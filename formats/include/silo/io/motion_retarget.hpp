// silo/io/motion_retarget.hpp - a whole captured motion as body-model poses, and
// how well the poses reproduce it.
//
// Input: a silo::io::motion and its landmark map (mocap_landmarks.hpp).  Output:
//   one 38-parameter pose per frame (silo/body/retarget.hpp), optionally on
//   body dimensions fitted to the captured skeleton, and the round-trip error.
// Round trip: forward kinematics of each pose (20 points, pelvis at the origin)
//   against the frame's landmarks moved so their pelvis is at the origin and
//   multiplied by `scale` (metres per file unit); the error of a point is the
//   3-D distance, reported in cm as the mean over frames and the 19 points other
//   than the pelvis (0 by construction) and as the maximum.
// Scale: the format's meters_per_unit when it has one (ASF :units), else the
//   ratio of the standard model's kinematic height (legs + trunk + neck + head,
//   retarget.hpp) to the figure's median one, i.e. every figure is taken to be
//   as tall as the standard 1.75 m model.
// Memory: allocates the per-frame vectors (tools and tests, not the tracker).
// Errors: none beyond those of map_landmarks; empty input gives empty output.
#pragma once

#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion.hpp"

#include "silo/body/body_dimensions.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/body/retarget.hpp"

#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace silo::io {

/// Landmarks of every frame of `m` (file units).
void motion_landmarks(const motion& m, const mocap_landmark_map& map, std::vector<silo::landmark_set>& out);

/// Median over frames of silo::kinematic_height (file units); 0 for no frames.
double median_kinematic_height(std::span<const silo::landmark_set> frames);

/// Metres per file unit and whether it was estimated from the figure's size.
struct unit_scale {
    double meters_per_unit = 0;
    bool estimated = true;
};

/// The format's meters_per_unit, or the standard-height estimate (see the header comment).
unit_scale motion_unit_scale(const motion& m, std::span<const silo::landmark_set> frames);

/// Scale that gives the figure the standard model's kinematic height (metres per file unit).
double standard_height_scale(std::span<const silo::landmark_set> frames);

/// Body dimensions fitted to a captured figure: per-side segment lengths and the
/// torso template are medians over all frames, in metres (`scale` metres per unit).
/// The torso points are measured in a frame built from the pelvis -> neck line and
/// the hip + shoulder lines.  The foot pitch is the median angle between foot and
/// shank (so the figure's median ankle angle is 0); the radii are the standard
/// figure's scaled with the kinematic height.
silo::body_dimensions fit_body_dimensions(std::span<const silo::landmark_set> frames, double scale);

/// Retarget every frame, each with the previous one as `previous` (continuous yaw and twists).
/// @param[out] poses    one per frame
/// @param[out] reports  optional, one per frame: which parameters were clamped
void retarget_frames(const silo::body_dimensions& dims, std::span<const silo::landmark_set> frames,
                     std::vector<silo::pose_vector>& poses, std::vector<silo::retarget_report>* reports = nullptr);

struct roundtrip_error {
    std::size_t frames = 0;
    double mean_cm = 0;            ///< over frames and the 19 non-pelvis points
    double p99_cm = 0;             ///< 99th percentile of the same point errors
    double max_cm = 0;
    std::size_t worst_frame = 0;
    silo::point_of_interest worst_point = silo::point_of_interest::pelvis;
    std::array<double, silo::point_count> mean_cm_per_point{};
    std::array<double, silo::point_count> max_cm_per_point{};
};

/// Model points of `poses` (on `dims`) against the landmarks (pelvis-centred, times `scale`).
roundtrip_error measure_roundtrip(const silo::body_dimensions& dims, std::span<const silo::landmark_set> frames,
                                  std::span<const silo::pose_vector> poses, double scale);

} // namespace silo::io
