// silo/body/mirror_pose.hpp - the left-right mirror of a pose, and the
// "kinetic jump" that gives the same orthographic silhouette (paper Fig. 4).
//
// What: mirror_pose(q) is the pose whose body is q's reflected through the
//   body's own sagittal plane (model X -> -X): left and right parameters swap
//   (the sign rule of pose_parameters.hpp makes the same numbers mean the same
//   motion on either side) and the midline roll, lateral bends and twists
//   change sign.  kinetic_jump(q) then turns that body by 180 degrees about the
//   vertical: R_y(pi) * mirror_x = the reflection of the line-of-sight axis of
//   a front camera, so every point keeps its image x and y and negates its
//   depth (with left and right labels exchanged).  A parallel view cannot tell
//   q from kinetic_jump(q); the lookup adds both so the chain can choose.
// Input -> output: a pose vector -> a pose vector (image mapping unchanged).
// Memory: none.  Errors: none.
#pragma once

#include "silo/body/pose_parameters.hpp"
#include "silo/body/rotation_maps.hpp"

#include <numbers>
#include <utility>

namespace silo {

/// The same motion of the other side: pose q reflected through the body's sagittal plane.
inline pose_vector mirror_pose(const pose_vector& q) noexcept {
    using pp = pose_parameter;
    pose_vector m = q;
    constexpr std::pair<pp, pp> sides[] = {
        {pp::l_shoulder_elevation, pp::r_shoulder_elevation}, {pp::l_shoulder_forward, pp::r_shoulder_forward},
        {pp::l_shoulder_twist, pp::r_shoulder_twist},         {pp::l_elbow_flexion, pp::r_elbow_flexion},
        {pp::l_forearm_pronation, pp::r_forearm_pronation},   {pp::l_wrist_flexion, pp::r_wrist_flexion},
        {pp::l_wrist_deviation, pp::r_wrist_deviation},       {pp::l_hip_flexion, pp::r_hip_flexion},
        {pp::l_hip_abduction, pp::r_hip_abduction},           {pp::l_hip_twist, pp::r_hip_twist},
        {pp::l_knee_flexion, pp::r_knee_flexion},             {pp::l_ankle_dorsiflexion, pp::r_ankle_dorsiflexion},
        {pp::l_foot_adduction, pp::r_foot_adduction},
    };
    for (const auto& [l, r] : sides) std::swap(m[index(l)], m[index(r)]);
    // Midline parameters about the vertical or the forward axis change sign under X -> -X.
    for (pp p : {pp::torso_yaw, pp::torso_roll, pp::neck_lateral, pp::neck_twist, pp::head_lateral, pp::head_twist})
        m[index(p)] = -m[index(p)];
    return m;
}

/// The pose with the identical silhouette in a parallel front view: mirrored and turned by pi.
inline pose_vector kinetic_jump(const pose_vector& q) noexcept {
    pose_vector m = mirror_pose(q);
    m[index(pose_parameter::torso_yaw)] = wrap_angle(m[index(pose_parameter::torso_yaw)] + std::numbers::pi);
    return m;
}

} // namespace silo
