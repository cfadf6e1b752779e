// silo/body/body_model.hpp - forward kinematics of the 15-part body model.
//
// What: pose (pose_parameters.hpp) + dimensions (body_dimensions.hpp) -> the
//   world orientation and both endpoints of every part and the 20 points of
//   interest (points_of_interest.hpp), in the model frame: Y up, the body
//   facing +Z at zero yaw, the performer's left +X, the pelvis at the origin.
// Joints (local rotation of a part relative to its parent, see rotation_maps.hpp):
//   torso        R_y(yaw) * exp(pitch X + roll Z)
//   neck, head   exp(flexion X + lateral Z) * R_y(twist)
//   upper arm    exp(w) * R_x(twist), w = (0, -forward, elevation) left, (0, forward, -elevation) right
//   lower arm    rot(-Y, flexion) * R_x(pronation) left, rot(+Y, flexion) * R_x(pronation) right
//   hand         exp(w), w = (0, -deviation, -flexion) left, (0, deviation, flexion) right
//   upper leg    exp(w) * R_y(-twist) left, w = (-flexion, 0, abduction); right: exp(-flexion, 0, -abduction) * R_y(twist)
//   lower leg    R_x(flexion)
//   foot         exp(-dorsiflexion X - adduction U) left, exp(-dorsiflexion X + adduction U) right,
//                U = (0, cos p, sin p) the foot's rest "up" for foot pitch p
//   (the right side is the mirror image of the left for the same numbers).
// The image parameters (35..37) do not move the model; to_image() applies them.
// Complexity: O(15).  Memory: no allocation; body_pose_frames is ~2.6 kB.
// Errors: none; any finite pose gives finite output.
#pragma once

#include "silo/body/body_dimensions.hpp"
#include "silo/body/body_parts.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/body/rotation_maps.hpp"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>

namespace silo {

/// Output of forward kinematics (model frame, model units).
struct body_pose_frames {
    std::array<Eigen::Matrix3d, body_part_count> rotation; ///< world orientation of each part's frame
    std::array<Eigen::Vector3d, body_part_count> proximal; ///< joint end of each part (torso: the pelvis)
    std::array<Eigen::Vector3d, body_part_count> distal;   ///< far end (torso: the neck base)
    std::array<Eigen::Vector3d, point_count> points;       ///< the 20 points of interest
};

/// Rotation of part `p` relative to its parent for pose `q`.
inline Eigen::Matrix3d local_rotation(body_part p, const pose_vector& q, const body_dimensions& d) noexcept {
    auto a = [&q](pose_parameter i) { return q[index(i)]; };
    using pp = pose_parameter;
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY();
    switch (p) {
    case body_part::torso:
        return axis_rotation(y, a(pp::torso_yaw)) * exp_map({a(pp::torso_pitch), 0.0, a(pp::torso_roll)});
    case body_part::neck:
        return exp_map({a(pp::neck_flexion), 0.0, a(pp::neck_lateral)}) * axis_rotation(y, a(pp::neck_twist));
    case body_part::head:
        return exp_map({a(pp::head_flexion), 0.0, a(pp::head_lateral)}) * axis_rotation(y, a(pp::head_twist));
    case body_part::l_upper_arm:
        return exp_map({0.0, -a(pp::l_shoulder_forward), a(pp::l_shoulder_elevation)}) *
               axis_rotation(x, a(pp::l_shoulder_twist));
    case body_part::r_upper_arm:
        return exp_map({0.0, a(pp::r_shoulder_forward), -a(pp::r_shoulder_elevation)}) *
               axis_rotation(x, a(pp::r_shoulder_twist));
    case body_part::l_lower_arm:
        return axis_rotation(-y, a(pp::l_elbow_flexion)) * axis_rotation(x, a(pp::l_forearm_pronation));
    case body_part::r_lower_arm:
        return axis_rotation(y, a(pp::r_elbow_flexion)) * axis_rotation(x, a(pp::r_forearm_pronation));
    case body_part::l_hand: return exp_map({0.0, -a(pp::l_wrist_deviation), -a(pp::l_wrist_flexion)});
    case body_part::r_hand: return exp_map({0.0, a(pp::r_wrist_deviation), a(pp::r_wrist_flexion)});
    case body_part::l_upper_leg:
        return exp_map({-a(pp::l_hip_flexion), 0.0, a(pp::l_hip_abduction)}) * axis_rotation(y, -a(pp::l_hip_twist));
    case body_part::r_upper_leg:
        return exp_map({-a(pp::r_hip_flexion), 0.0, -a(pp::r_hip_abduction)}) * axis_rotation(y, a(pp::r_hip_twist));
    case body_part::l_lower_leg: return axis_rotation(x, a(pp::l_knee_flexion));
    case body_part::r_lower_leg: return axis_rotation(x, a(pp::r_knee_flexion));
    case body_part::l_foot:
    case body_part::r_foot: {
        const Eigen::Vector3d u(0.0, std::cos(d.foot_pitch), std::sin(d.foot_pitch));
        const bool left = p == body_part::l_foot;
        const double dorsi = left ? a(pp::l_ankle_dorsiflexion) : a(pp::r_ankle_dorsiflexion);
        const double add = left ? a(pp::l_foot_adduction) : a(pp::r_foot_adduction);
        return exp_map(-dorsi * x + (left ? -add : add) * u);
    }
    }
    return Eigen::Matrix3d::Identity();
}

/// Distal direction of part `p` in its own frame (its rest direction).
inline Eigen::Vector3d part_axis(body_part p, const body_dimensions& d) noexcept {
    if (p == body_part::l_foot || p == body_part::r_foot) return foot_rest_direction(d);
    return rest_direction(p);
}

namespace detail {
/// Part i's frame and ends, its parent's already in `out`.
inline void forward_kinematics_part(const body_dimensions& d, const pose_vector& q, body_pose_frames& out, std::size_t i) noexcept {
    const auto p = static_cast<body_part>(i);
    const Eigen::Matrix3d local = local_rotation(p, q, d);
    const int parent = body_part_parent[i];
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    if (parent < 0) {
        out.rotation[i] = local;
    } else {
        const auto par = static_cast<std::size_t>(parent);
        out.rotation[i] = out.rotation[par] * local;
        const Eigen::Matrix3d& rt = out.rotation[index(body_part::torso)];
        switch (p) {
        case body_part::neck: origin = rt * d.neck; break;
        case body_part::l_upper_arm: origin = rt * d.shoulder[0]; break;
        case body_part::r_upper_arm: origin = rt * d.shoulder[1]; break;
        case body_part::l_upper_leg: origin = rt * d.hip[0]; break;
        case body_part::r_upper_leg: origin = rt * d.hip[1]; break;
        default: origin = out.distal[par]; break;
        }
    }
    out.proximal[i] = origin;
    out.distal[i] = parent < 0 ? Eigen::Vector3d(out.rotation[i] * d.neck)
                               : Eigen::Vector3d(origin + out.rotation[i] * part_axis(p, d) * part_length(d, p));
}

/// The 20 points from the part frames in `out`.
inline void forward_kinematics_points(const body_dimensions& d, body_pose_frames& out) noexcept {
    using pi = point_of_interest;
    auto set = [&out](pi poi, const Eigen::Vector3d& v) { out.points[index(poi)] = v; };
    auto prox = [&out](body_part p) -> const Eigen::Vector3d& { return out.proximal[index(p)]; };
    auto dist = [&out](body_part p) -> const Eigen::Vector3d& { return out.distal[index(p)]; };
    set(pi::head, d.head_top != 0 ? Eigen::Vector3d(dist(body_part::head) + out.rotation[index(body_part::head)] * (d.head_top * rest_direction(body_part::head)))
                                  : dist(body_part::head));
    set(pi::neck, prox(body_part::neck));
    set(pi::pelvis, Eigen::Vector3d::Zero());
    set(pi::chest, out.rotation[index(body_part::torso)] * d.chest);
    set(pi::l_shoulder, prox(body_part::l_upper_arm));
    set(pi::r_shoulder, prox(body_part::r_upper_arm));
    set(pi::l_elbow, dist(body_part::l_upper_arm));
    set(pi::r_elbow, dist(body_part::r_upper_arm));
    set(pi::l_wrist, dist(body_part::l_lower_arm));
    set(pi::r_wrist, dist(body_part::r_lower_arm));
    set(pi::l_hand, dist(body_part::l_hand));
    set(pi::r_hand, dist(body_part::r_hand));
    set(pi::l_hip, prox(body_part::l_upper_leg));
    set(pi::r_hip, prox(body_part::r_upper_leg));
    set(pi::l_knee, dist(body_part::l_upper_leg));
    set(pi::r_knee, dist(body_part::r_upper_leg));
    set(pi::l_ankle, dist(body_part::l_lower_leg));
    set(pi::r_ankle, dist(body_part::r_lower_leg));
    set(pi::l_toe, dist(body_part::l_foot));
    set(pi::r_toe, dist(body_part::r_foot));
}
} // namespace detail

/// Forward kinematics.
/// @param[in]  d     body dimensions (model units)
/// @param[in]  q     pose; entries 35..37 (image mapping) are ignored
/// @param[out] out   part frames, endpoints and the 20 points, pelvis at the origin
inline void forward_kinematics(const body_dimensions& d, const pose_vector& q, body_pose_frames& out) noexcept {
    for (std::size_t i = 0; i < body_part_count; ++i) detail::forward_kinematics_part(d, q, out, i);
    detail::forward_kinematics_points(d, out);
}

/// Update `out`, the frames of a pose that differs from q only in parameters that move the parts
/// in `parts` (bit i: part i; a part's children with it): those parts' frames computed again, every
/// other part's kept, the points redone.  The same numbers as forward_kinematics(d, q, out), at a
/// fraction of the cost for a limb.  WHY: the fit's Jacobian moves one parameter at a time.
inline void forward_kinematics_update(const body_dimensions& d, const pose_vector& q, std::uint32_t parts,
                                      body_pose_frames& out) noexcept {
    for (std::size_t i = 0; i < body_part_count; ++i)
        if ((parts >> i) & 1u) detail::forward_kinematics_part(d, q, out, i);
    detail::forward_kinematics_points(d, out);
}

/// Image position of a model point under the pose's image mapping, front view
/// (ortho_camera at azimuth 0): x = tx + s X, y = ty - s Y (y grows downwards).
inline Eigen::Vector2d to_image(const Eigen::Vector3d& model_point, const pose_vector& q) noexcept {
    const double s = q[index(pose_parameter::image_scale)];
    return {q[index(pose_parameter::image_tx)] + s * model_point.x(),
            q[index(pose_parameter::image_ty)] - s * model_point.y()};
}

} // namespace silo
