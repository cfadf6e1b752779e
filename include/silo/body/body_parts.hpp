// silo/body/body_parts.hpp - the 15 rigid parts of the body model and their tree.
//
// What: the paper's articulated model (§2): head, neck, torso, upper and lower
//   arms, hands, upper and lower legs and feet.  The torso is the root; the
//   neck hangs from the torso and the head from the neck; each upper arm and
//   upper leg hangs from the torso, then lower arm -> hand, lower leg -> foot.
// Input -> output: constexpr tables (parent, name, side, rest direction).
// Model frame (every header of silo/body uses it): Y up; at zero yaw the body
//   faces +Z; the performer's own left is +X.  "Left"/"right" always mean the
//   performer's left and right, never the viewer's.
// Rest (all parameters zero, see pose_parameters.hpp): standing upright, legs
//   straight down, feet forward, arms straight out sideways (a T-pose) with the
//   palms down and thumbs forward, head up.  Each part's frame is then the model
//   frame; a part's rest direction is where its distal end points in that pose.
// Complexity and memory: tables only; no allocation, no exceptions.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace silo {

/// The performer's side.  Arrays indexed by side use 0 = left, 1 = right.
enum class side : std::uint8_t { left = 0, right = 1 };

/// The 15 parts, parents before children (so one pass in this order is forward kinematics).
enum class body_part : std::uint8_t {
    torso,
    neck,
    head,
    l_upper_arm,
    r_upper_arm,
    l_lower_arm,
    r_lower_arm,
    l_hand,
    r_hand,
    l_upper_leg,
    r_upper_leg,
    l_lower_leg,
    r_lower_leg,
    l_foot,
    r_foot,
};

inline constexpr std::size_t body_part_count = 15;

constexpr std::size_t index(body_part p) noexcept { return static_cast<std::size_t>(p); }

/// Names in enum order, e.g. "l_upper_arm".
inline constexpr std::array<std::string_view, body_part_count> body_part_names = {
    "torso",       "neck",        "head",        "l_upper_arm", "r_upper_arm", "l_lower_arm", "r_lower_arm", "l_hand",
    "r_hand",      "l_upper_leg", "r_upper_leg", "l_lower_leg", "r_lower_leg", "l_foot",      "r_foot",
};

/// Parent part index (-1 for the torso, the root).
inline constexpr std::array<int, body_part_count> body_part_parent = {
    -1,                        // torso
    0,                         // neck <- torso
    1,                         // head <- neck
    0,  0,                     // upper arms <- torso
    3,  4,                     // lower arms <- upper arms
    5,  6,                     // hands <- lower arms
    0,  0,                     // upper legs <- torso
    9,  10,                    // lower legs <- upper legs
    11, 12,                    // feet <- lower legs
};

/// 0 = left, 1 = right, 2 = on the midline (torso, neck, head).
inline constexpr std::array<int, body_part_count> body_part_side = {2, 2, 2, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1};

/// Rest direction of a part (proximal -> distal end) in its parent's frame at rest.
/// For the feet this is +Z before the pitch: the foot points forward and
/// body_dimensions::foot_pitch tilts it down (see foot_rest_direction).
inline Eigen::Vector3d rest_direction(body_part p) noexcept {
    switch (p) {
    case body_part::torso:
    case body_part::neck:
    case body_part::head: return Eigen::Vector3d::UnitY();
    case body_part::l_upper_arm:
    case body_part::l_lower_arm:
    case body_part::l_hand: return Eigen::Vector3d::UnitX();
    case body_part::r_upper_arm:
    case body_part::r_lower_arm:
    case body_part::r_hand: return -Eigen::Vector3d::UnitX();
    case body_part::l_upper_leg:
    case body_part::r_upper_leg:
    case body_part::l_lower_leg:
    case body_part::r_lower_leg: return -Eigen::Vector3d::UnitY();
    case body_part::l_foot:
    case body_part::r_foot: return Eigen::Vector3d::UnitZ();
    }
    return Eigen::Vector3d::UnitY();
}

} // namespace silo
