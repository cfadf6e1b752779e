// silo/io/bvh.hpp - Biovision Hierarchy (BVH) reader and writer.
//
// Input: a BVH file as a memory span (the primary entry point; the file
// overload only reads the file into memory and calls it).  Output: a
// silo::io::motion.  Copes with every conversion family in the shared CMU
// data: any channel order per joint, End Site blocks, CR, LF and CRLF mixed
// in one file, tabs, "Frame Time: .0083333", 100+ joint iClone skeletons.
//
// Root OFFSET rule (loaders disagree; see docs/mocap.md):  if the root has
// position channels, a non-zero OFFSET and frame 0's position channels equal
// that OFFSET (within 1e-3 of its length, or 1e-4 units), the file is
// "duplicated offset" (MotionBuilder 7.5 exports) and the OFFSET is ignored;
// otherwise OFFSET + channels is used.  Both readings of every shared file
// match the independent three.js/Assimp reference this way.
//
// Untrusted input: limits on joints, channels, frames, line length and total
// values are checked before anything is allocated; every failure returns a
// parse_result with line:column and a message; nothing is partially returned.
#pragma once

#include "silo/io/motion.hpp"
#include "silo/io/parse_result.hpp"

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace silo::io {

struct bvh_options {
    std::size_t max_joints = 1024;        ///< joints + end sites
    std::size_t max_channels = 6 * 1024;  ///< values per frame
    std::size_t max_frames = 10'000'000;
    std::size_t max_values = 200'000'000; ///< frames x channels (1.6 GB of doubles)
    std::size_t max_line_length = 1 << 20;
    std::size_t max_depth = 256;          ///< nesting of JOINT blocks
};

/// Parse BVH text.  `source_name` is used in error messages only.
parse_result read_bvh(std::span<const char> text, motion& out, const bvh_options& options = {},
                      std::string_view source_name = "<memory>");

/// Read a BVH file (thin wrapper over the span overload).
parse_result read_bvh_file(const std::string& path, motion& out, const bvh_options& options = {});

/// Write `m` as BVH text (LF line ends, %.9g numbers).  Joints with a non-identity
/// axis (ASF input) are written with their axis folded into the rotation, as Z Y X
/// channels, so any motion can be exported.
std::string write_bvh(const motion& m);

} // namespace silo::io
