// silo/io/mocap_file.hpp - open any supported motion-capture file by name.
//
// `.bvh` goes to the BVH reader; `.amc` to the ASF/AMC reader with its
// skeleton, which is either given (mocap_file_options::asf_path) or found
// beside the AMC: first `<subject>.asf` where the subject is the AMC name up
// to its first '_' (CMU's `02_01.amc` -> `02.asf`), else the only `.asf` in
// that folder.  Anything else is rejected with a message that lists what is
// supported.  Tools use this so that every command takes every format.
#pragma once

#include "silo/io/motion.hpp"
#include "silo/io/parse_result.hpp"

#include <string>
#include <vector>

namespace silo::io {

struct mocap_file_options {
    std::string asf_path;            ///< skeleton for an AMC file; empty: look beside it
    double amc_frame_time = 1.0 / 120.0; ///< AMC stores no rate; CMU captured at 120 fps
};

/// True for the file names read_mocap_file accepts (.bvh, .amc, any case).
bool is_mocap_file_name(const std::string& path);

/// The ASF that read_mocap_file would use for `amc_path` ("" when none is found).
std::string find_asf_for(const std::string& amc_path);

parse_result read_mocap_file(const std::string& path, motion& out, const mocap_file_options& options = {});

/// Every mocap file under the given files and folders (folders searched recursively,
/// sorted), for tools that take "MOCAP..." arguments.
std::vector<std::string> expand_mocap_paths(const std::vector<std::string>& inputs);

} // namespace silo::io
