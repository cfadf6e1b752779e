// silo/io/gltf_export.hpp - animated skeletons (with simple solids) to glTF 2.0.
//
// What: an animated_skeleton (joints with names, parents and a rest local
//   transform; per frame a local rotation and translation of every joint; the
//   frame times) plus optional solids rigidly attached to joints (tapered
//   capsules or boxes, so a viewer shows a figure, not bare bones) -> one glTF
//   asset: a node per joint, a skin (inverse bind matrices of the rest pose),
//   one skinned mesh of all solids (POSITION, NORMAL, COLOR_0, JOINTS_0,
//   WEIGHTS_0; every vertex bound to its one joint with weight 1), one
//   animation with LINEAR rotation/translation channels at the frame times, a
//   scene, asset.generator "silo".  Units are the skeleton's (glTF: metres, Y up).
// Out: a .glb (default) or a .gltf with its .bin beside it, or GLB bytes in
//   memory.  Files are written atomically (temporary files, then rename): a
//   failed export leaves no new file behind.
// export_motion_gltf turns any silo::io::motion (BVH, ASF/AMC; channels and
//   axis as in motion.hpp) into an animated_skeleton, with a bone-shaped
//   capsule from each joint to each child, and exports it; the world positions
//   of the glTF nodes equal joint_positions() of the motion (tests: 1e-4).
// Errors: false with `error` set to a sentence; nothing throws on bad input.
//   Memory: allocates (the asset is built in memory, serialised by tinygltf).
#pragma once

#include "silo/io/motion.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace silo::io {

struct skeleton_joint {
    std::string name;
    int parent = -1; ///< index of the parent joint (< own index); -1 only for joint 0, the root
    Eigen::Vector3d rest_translation = Eigen::Vector3d::Zero();          ///< local, in the parent's frame
    Eigen::Quaterniond rest_rotation = Eigen::Quaterniond::Identity();   ///< local
    bool animate_rotation = true;     ///< emit a rotation channel (else the rest rotation holds)
    bool animate_translation = false; ///< emit a translation channel (typically only the root)
};

enum class part_shape : std::uint8_t {
    capsule, ///< a tapered capsule: hemispheres of radius_a at a and radius_b at b, joined by a cone
    box,     ///< a tapered box: square sections of half-width radius_a at a and radius_b at b
};

/// A solid rigidly attached to a joint (it moves with the joint's frame).
struct joint_part {
    int joint = 0;
    part_shape shape = part_shape::capsule;
    Eigen::Vector3d a = Eigen::Vector3d::Zero(); ///< first end, in the joint's local frame
    Eigen::Vector3d b = Eigen::Vector3d::Zero(); ///< second end, in the joint's local frame
    double radius_a = 0, radius_b = 0;          ///< > 0
    Eigen::Vector3f color{0.8f, 0.8f, 0.8f};     ///< linear RGB in [0, 1] (COLOR_0)
    /// Elliptic sections (capsule only; the body model's parts, render_silhouette.hpp):
    /// radius_a / radius_b lie along `u` (made perpendicular to b - a), radius_a_v /
    /// radius_b_v along (b - a) x u, and each cap reaches min(section semi-axes) past
    /// its end.  0 (the default) = a circular section of radius_a / radius_b.
    Eigen::Vector3d u = Eigen::Vector3d::Zero(); ///< in the joint's local frame; zero: any direction
    double radius_a_v = 0, radius_b_v = 0;       ///< >= 0
};

struct animated_skeleton {
    std::vector<skeleton_joint> joints;         ///< #J, parents before children, one root (joint 0)
    std::vector<double> times;                  ///< #F seconds, >= 0, strictly increasing (also as float)
    std::vector<Eigen::Quaterniond> rotations;  ///< #F x #J, row-major: local rotation of joint j at frame f
    std::vector<Eigen::Vector3d> translations;  ///< #F x #J, row-major: local translation (used where animated)
    std::vector<joint_part> parts;              ///< may be empty (then no mesh and no skin)

    std::size_t frame_count() const noexcept { return times.size(); }
    Eigen::Quaterniond& rotation(std::size_t f, std::size_t j) { return rotations[f * joints.size() + j]; }
    const Eigen::Quaterniond& rotation(std::size_t f, std::size_t j) const { return rotations[f * joints.size() + j]; }
    Eigen::Vector3d& translation(std::size_t f, std::size_t j) { return translations[f * joints.size() + j]; }
    const Eigen::Vector3d& translation(std::size_t f, std::size_t j) const { return translations[f * joints.size() + j]; }

    /// Size times/rotations/translations for `frames` frames (after the joints are set),
    /// every frame holding the rest pose and times zero (fill them in afterwards).
    void resize_frames(std::size_t frames);
};

/// "" if `s` can be exported, else why not (sizes, parents, non-finite or
/// non-increasing values, bad radii, more than 65535 joints, ...).
std::string check_animated_skeleton(const animated_skeleton& s);

enum class gltf_container : std::uint8_t {
    glb,           ///< one binary file
    gltf_with_bin, ///< a JSON .gltf and a .bin beside it, named after the .gltf ("walk.gltf" -> "walk.bin")
};

struct gltf_export_options {
    gltf_container container = gltf_container::glb;
    std::string animation_name = "motion";
    std::string scene_name = "silo";
    int capsule_segments = 12; ///< around the axis (>= 3)
    int capsule_rings = 4;     ///< per hemisphere (>= 1)
};

/// The asset as GLB bytes.
/// @param[out] glb  the whole file (12-byte header, JSON chunk, BIN chunk)
bool write_glb(const animated_skeleton& s, std::vector<unsigned char>& glb, std::string& error,
               const gltf_export_options& options = {});

/// Write `path` (a .glb, or with gltf_container::gltf_with_bin a .gltf plus its .bin).
bool export_gltf(const animated_skeleton& s, const std::string& path, std::string& error,
                 const gltf_export_options& options = {});

struct motion_gltf_options {
    /// Metres per file unit; 0: motion::meters_per_unit when the file says (ASF), else 1.
    double scale = 0;
    std::size_t every = 1;   ///< keep frames 0, every, 2*every, ... (>= 1)
    bool bones = true;       ///< a capsule from each joint to each child (else only the skeleton)
    double bone_radius = 0;  ///< radius at a bone's start, in file units; 0: from the bone and figure size
    gltf_export_options gltf;
};

/// The animated skeleton of `m` (local transforms taken from forward_kinematics,
/// so the exported world positions equal joint_positions(m, f) * scale).
bool motion_to_animated_skeleton(const motion& m, animated_skeleton& out, std::string& error,
                                 const motion_gltf_options& options = {});

/// motion_to_animated_skeleton, then export_gltf.
bool export_motion_gltf(const motion& m, const std::string& path, std::string& error,
                        const motion_gltf_options& options = {});

/// The scale export_motion_gltf uses for `m` with `options` (metres per file unit).
double motion_export_scale(const motion& m, const motion_gltf_options& options) noexcept;

} // namespace silo::io
