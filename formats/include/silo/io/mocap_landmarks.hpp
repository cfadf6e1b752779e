// silo/io/mocap_landmarks.hpp - find the body model's 20 points on a captured skeleton.
//
// Input: a silo::io::motion from any reader (BVH of every shared conversion
//   family, ASF/AMC).  Output: for each point of interest (points_of_interest.hpp)
//   and each retargeting cue (skull joint, face point, thumb side) the joint that
//   carries it and an offset in that joint's frame; landmarks_at() then gives
//   the world positions of one frame as a silo::landmark_set.
// Names: each landmark has an ordered list of candidate joint names covering
//   cgspeed-mb (+2008, re-saved), cgspeed-max, cgspeed-daz, MotionBuilder 7.5 /
//   ASF bone names (ASF joint = bone start) and iClone CC (both root variants).
//   The first candidate that exists AND passes the structural checks wins, so
//   "LeftShoulder" (the clavicle in cgspeed-mb, the upper arm in cgspeed-max) is
//   only taken when no "LeftArm" exists and it is the elbow's ancestor away from
//   the neck.  Checks: elbow below shoulder, wrist below elbow, hand below wrist
//   and not at it, knee below hip, ankle below knee, toe below ankle, the pelvis
//   above both hips and the neck, the neck above the skull and not above the
//   shoulders.  Points a skeleton lacks are derived (documented in
//   docs/body-model.md): head top without an end site, toe from the foot's end
//   site, face point without eyes.  Derived points ride rigidly on a joint, with
//   the offset taken from the rest pose (all channels zero).
// Errors: map_landmarks returns false and names the landmark and the names it
//   tried.  Memory: map_landmarks allocates (one rest-pose copy of the
//   motion's skeleton); landmarks_at does not.
#pragma once

#include "silo/io/motion.hpp"

#include "silo/body/retarget.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <span>
#include <string>

namespace silo::io {

/// Where one landmark comes from: world position = world(joint) * local.
struct landmark_source {
    int joint = -1;                                  ///< index into motion::joints (may be an end site)
    Eigen::Vector3d local = Eigen::Vector3d::Zero(); ///< offset in that joint's frame; zero = the joint itself
    std::string description;                         ///< e.g. "LeftArm", "EndSite_Head", "rigid on head: ..."
};

struct mocap_landmark_map {
    std::array<landmark_source, silo::point_count> points;
    landmark_source skull, face;
    std::array<landmark_source, 2> thumb;
    bool has_skull = false, has_face = false;
    std::array<bool, 2> has_thumb{};
    /// Mean over sampled frames of cos(angle) between the skeleton's left-right axis
    /// (left hip - right hip + left shoulder - right shoulder) and the performer's
    /// left (up x forward, forward from the feet): near +1 when "left" is the
    /// performer's left, negative for a mirrored skeleton.
    double left_is_left = 0;
    double figure_scale = 0; ///< rest leg length / the standard model's (file units per metre)
};

/// Map the joints of `m` to the landmarks.
/// @param[in]  m      the motion (any reader); at least one frame
/// @param[out] out    the mapping
/// @param[out] error  on failure: e.g. "no joint for landmark 'l_elbow' (tried LeftForeArm, ...)"
/// @return false when a landmark cannot be found
bool map_landmarks(const motion& m, mocap_landmark_map& out, std::string& error);

/// Landmarks of frame f (file units, the motion's axes; Y up for every shared family).
/// @param[in]  scratch  m.joints.size() transforms of workspace
/// @param[out] out      the 20 points and the cues the map has
void landmarks_at(const motion& m, const mocap_landmark_map& map, std::size_t f,
                  std::span<Eigen::Isometry3d> scratch, silo::landmark_set& out);

} // namespace silo::io
