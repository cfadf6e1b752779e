// silo/body/points_of_interest.hpp - the 20 evaluation points of the body (paper §3.1).
//
// What: the points the paper measures tracking error on, in THIS order:
//   head (top of the head), neck (base of the neck), pelvis, chest, shoulders,
//   elbows, wrists, hands, hips, knees, ankles, toes; left/right are the
//   performer's own.  Forward kinematics (body_model.hpp) computes them from a
//   pose, and the retargeting (retarget.hpp) computes a pose from them.
// Where each point is on the model: head = distal end of the head part; neck =
//   the torso's neck-base point (proximal end of the neck part); pelvis = the
//   torso origin; chest = the torso's chest point; shoulder, hip = proximal ends
//   of the upper arm, upper leg; elbow, wrist, hand = distal ends of the upper
//   arm, lower arm, hand; knee, ankle, toe = distal ends of the upper leg, lower
//   leg, foot.  On captured skeletons: silo/io/mocap_landmarks.hpp.
// Memory: constexpr tables.  Errors: none.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace silo {

enum class point_of_interest : std::uint8_t {
    head,
    neck,
    pelvis,
    chest,
    l_shoulder,
    r_shoulder,
    l_elbow,
    r_elbow,
    l_wrist,
    r_wrist,
    l_hand,
    r_hand,
    l_hip,
    r_hip,
    l_knee,
    r_knee,
    l_ankle,
    r_ankle,
    l_toe,
    r_toe,
};

inline constexpr std::size_t point_count = 20;

constexpr std::size_t index(point_of_interest p) noexcept { return static_cast<std::size_t>(p); }

inline constexpr std::array<std::string_view, point_count> point_names = {
    "head",    "neck",    "pelvis",  "chest", "l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist",
    "l_hand",  "r_hand",  "l_hip",   "r_hip", "l_knee",     "r_knee",     "l_ankle", "r_ankle", "l_toe",   "r_toe",
};

/// The same point on the other side (the midline points map to themselves).
constexpr point_of_interest mirror(point_of_interest p) noexcept {
    const auto i = static_cast<std::uint8_t>(p);
    if (i < index(point_of_interest::l_shoulder)) return p;
    return static_cast<point_of_interest>(i ^ 1u); // l/r pairs are (even, odd) from l_shoulder on
}

} // namespace silo
