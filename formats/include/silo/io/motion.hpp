// silo/io/motion.hpp - the one motion type that every mocap reader produces.
//
// A motion is a skeleton (a flat array of joints in depth-first file order,
// each with its parent index, rest offset and channels) plus a frames x
// channels matrix of channel values and a frame time.  BVH maps onto it
// directly; ASF/AMC maps onto it with one addition, a per-joint constant
// "axis" rotation C, so that a joint's local rotation is C * M(channels) * C^T
// (the Acclaim convention; C is the identity for BVH).
//
// Conventions (the same for every reader):
//   * lengths in the file's own units; `meters_per_unit` says how to convert
//     when the format tells us (ASF :units), or is 0 when unknown (BVH);
//   * rotation channels in degrees (AMC :RADIANS values are converted);
//   * channel rotations compose in listed order as intrinsic rotations, so
//     "Zrotation Yrotation Xrotation" is R = Rz * Ry * Rx (column vectors);
//   * a joint's world transform is parent * T(offset + position channels) *
//     C * R * C^T, except that a root whose OFFSET duplicates its position
//     channels drops the OFFSET (see root_offset_rule).
// Forward kinematics (forward_kinematics below) follows these rules and has
// been checked against three.js's BVHLoader on every shared file.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace silo::io {

enum class channel_type : std::uint8_t { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

constexpr bool is_rotation(channel_type c) noexcept { return c >= channel_type::x_rotation; }
constexpr int channel_axis(channel_type c) noexcept { return static_cast<int>(c) % 3; }

/// How a root that has position channels uses its OFFSET.
enum class root_offset_rule : std::uint8_t {
    add,    ///< translation = OFFSET + channels (three.js; the channels are relative to the OFFSET)
    ignore, ///< translation = channels (Assimp, Blender; the OFFSET duplicates frame 0's channels)
};

struct channel_limit {
    double min = 0, max = 0;
    bool present = false;
};

struct joint {
    std::string name;
    int parent = -1;                ///< index into motion::joints, -1 for the root
    bool end_site = false;          ///< a BVH End Site / ASF leaf tip: no channels
    Eigen::Vector3d offset = Eigen::Vector3d::Zero(); ///< rest translation from the parent, in parent axes
    /// Constant pre-rotation C (ASF `axis`); identity for BVH.
    Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();
    int first_channel = 0;          ///< index of this joint's first value in a frame row
    std::vector<channel_type> channels;
    std::vector<channel_limit> limits; ///< per channel (ASF `limits`), empty when the format has none
};

enum class motion_format : std::uint8_t { bvh, asf_amc };

struct motion {
    motion_format format = motion_format::bvh;
    std::string source;             ///< file name the motion came from (for messages)
    std::vector<joint> joints;      ///< depth-first; parents[i] < i
    std::size_t channel_count = 0;  ///< values per frame
    std::size_t frame_count = 0;
    double frame_time = 0;          ///< seconds per frame (BVH "Frame Time"; AMC: the caller's rate)
    std::vector<double> values;     ///< frame_count x channel_count, row-major
    double meters_per_unit = 0;     ///< 0 when the format does not say
    std::string units;              ///< human-readable description of the length unit
    root_offset_rule root_rule = root_offset_rule::add;
    std::string root_rule_reason;   ///< why the reader chose root_rule

    std::span<const double> frame(std::size_t f) const noexcept {
        return {values.data() + f * channel_count, channel_count};
    }
    std::span<double> frame(std::size_t f) noexcept { return {values.data() + f * channel_count, channel_count}; }

    /// Index of the joint named `name`, or -1.
    int find_joint(std::string_view name) const noexcept {
        for (std::size_t i = 0; i < joints.size(); ++i)
            if (joints[i].name == name) return static_cast<int>(i);
        return -1;
    }
};

/// World transforms of every joint at frame `f`.
/// @param[out] world  joints.size() transforms (caller storage; nothing is allocated)
/// @pre f < m.frame_count and world.size() >= m.joints.size()
void forward_kinematics(const motion& m, std::size_t f, std::span<Eigen::Isometry3d> world);

/// World positions of every joint at frame `f` (the translation of each world transform).
/// @param[out] positions  joints.size() points
/// @param      scratch    joints.size() transforms of workspace
void joint_positions(const motion& m, std::size_t f, std::span<Eigen::Vector3d> positions,
                     std::span<Eigen::Isometry3d> scratch);

/// Convenience: positions of frame f in a fresh vector (allocates; for tools and tests).
std::vector<Eigen::Vector3d> joint_positions(const motion& m, std::size_t f);

/// Rotation of a list of rotation channels applied in order (degrees), intrinsic.
Eigen::Matrix3d rotation_from_channels(std::span<const channel_type> channels, std::span<const double> values);

} // namespace silo::io
