// silo/io/asf_amc.hpp - Acclaim ASF (skeleton) + AMC (motion) reader, for the CMU originals.
//
// In: ASF and AMC text as memory spans (the *_file wrappers only read the file).
// Out: read_asf fills an asf_skeleton (all the ASF says, angles in degrees);
// read_amc reads a motion against it into silo::io::motion (see motion.hpp):
//   * one joint per bone at the bone's START: offset = parent direction*length
//     (the root joint's offset is the :root position, root_rule add); axis =
//     the bone's `axis` C; a leaf bone gets an end site "EndSite_<bone>";
//   * Acclaim's "dof rx ry rz" is M = Rz*Ry*Rx and "axis ax ay az XYZ" is
//     C = Rz*Ry*Rx (the first listed is applied first), so rotation channels
//     are stored in REVERSED dof order; verified against the BVH twins (tests);
//   * tx/ty/tz (in the bone's axis frame) and l (stretch along the parent)
//     become one x/y/z position triple per joint; rotations are in degrees.
// Errors: no asserts, no throws, no partial output: a parse_result with
// line:column ("02_01.amc:14:1: bone 'lfoo' is not in the ASF").  Limits on
// untrusted input (bones, line length, frames, values) are checked before
// anything is allocated; a bone has at most 7 dofs (repeats are rejected).
#pragma once

#include "silo/io/motion.hpp"
#include "silo/io/parse_result.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace silo::io {

/// One ASF degree of freedom.  `l` is the bone-length (stretch) dof.
enum class asf_dof : std::uint8_t { rx, ry, rz, tx, ty, tz, l };

constexpr bool is_rotation(asf_dof d) noexcept { return d <= asf_dof::rz; }

/// "rx", "tz", "l", ...
std::string_view to_string(asf_dof d) noexcept;

struct asf_bone {
    std::string name;
    std::size_t id = 0;                       ///< the ASF `id` (0 when absent); not used for lookup
    Eigen::Vector3d direction = Eigen::Vector3d::Zero(); ///< in global rest axes, as written
    double length = 0;                        ///< ASF length units
    Eigen::Vector3d axis_angles = Eigen::Vector3d::Zero(); ///< ax ay az, degrees
    std::string axis_order = "XYZ";           ///< first letter is applied first
    Eigen::Matrix3d axis = Eigen::Matrix3d::Identity(); ///< C built from axis_angles and axis_order
    std::vector<asf_dof> dofs;                ///< in file order = the order of AMC values
    std::vector<channel_limit> limits;        ///< one per dof (rotations in degrees), or empty
    int parent = -1;                          ///< index into asf_skeleton::bones, -1 = the root
    std::vector<int> children;                ///< in :hierarchy order
    std::size_t line = 0, column = 0;         ///< where the bone's `name` is (for messages)
};

struct asf_root {
    std::vector<asf_dof> order;               ///< `order`: translations/rotations, AMC value order
    std::string axis_order = "XYZ";           ///< `axis`: rotation order of `orientation`
    Eigen::Vector3d position = Eigen::Vector3d::Zero();    ///< translation preset (length units)
    Eigen::Vector3d orientation = Eigen::Vector3d::Zero(); ///< rotation preset, degrees
    Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();    ///< C of the root, from orientation
    std::vector<int> children;
};

struct asf_skeleton {
    std::string source;                       ///< file name (for messages)
    std::string version, name;
    double mass = 1.0;                        ///< :units mass
    double length = 1.0;                      ///< :units length (CMU: 0.45)
    bool angles_in_degrees = true;            ///< :units angle (deg, the default, or rad)
    asf_root root;
    std::vector<asf_bone> bones;              ///< in :bonedata order

    /// Index of the bone named `n` (not "root"), or -1.
    int find_bone(std::string_view n) const noexcept;
    /// 0.0254 / length: CMU's length 0.45 gives 0.0564444 m per unit.
    double meters_per_unit() const noexcept { return 0.0254 / length; }
};

struct asf_options {
    std::size_t max_bones = 1024;
    std::size_t max_line_length = 1 << 20;
};

struct amc_options {
    double frame_time = 1.0 / 120.0;          ///< AMC stores no rate; CMU captured at 120 fps (60 for some)
    std::size_t max_frames = 10'000'000;
    std::size_t max_values = 200'000'000;     ///< frames x channels
    std::size_t max_line_length = 1 << 20;
};

/// Parse ASF text into `out` (untouched on failure).
parse_result read_asf(std::span<const char> text, asf_skeleton& out, const asf_options& options = {},
                      std::string_view source_name = "<memory>");
parse_result read_asf_file(const std::string& path, asf_skeleton& out, const asf_options& options = {});

/// Parse AMC text against `skeleton` into `out` (untouched on failure).
/// Frames must be numbered 1, 2, 3, ...  Under :FULLY-SPECIFIED (every CMU file)
/// a frame that omits a bone with dofs is an error; without it the omitted bone's
/// values are 0 (its rest pose).  Without :DEGREES / :RADIANS the ASF angle unit is used.
parse_result read_amc(std::span<const char> text, const asf_skeleton& skeleton, motion& out,
                      const amc_options& options = {}, std::string_view source_name = "<memory>");
parse_result read_amc_file(const std::string& path, const asf_skeleton& skeleton, motion& out,
                           const amc_options& options = {});

} // namespace silo::io
