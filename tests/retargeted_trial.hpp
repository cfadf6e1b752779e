// Test helper: a bundled CMU trial retargeted to the standard body model, one pose per frame
// (the poses the library is built from; tests render them as observations).
#pragma once

#include "support.hpp"

#include "silo/body/body_dimensions.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion_retarget.hpp"

#include <string>
#include <vector>

namespace silo::test {

/// @param[in] relative  path below the source tree, e.g. "data/eval/mocap/asf-amc/16/16_15.amc"
inline std::vector<silo::pose_vector> retargeted_trial(const std::string& relative) {
    silo::io::motion m;
    REQUIRE(silo::io::read_mocap_file((source_dir() / relative).string(), m, {}));
    silo::io::mocap_landmark_map map;
    std::string err;
    REQUIRE_MESSAGE(silo::io::map_landmarks(m, map, err), err);
    std::vector<silo::landmark_set> lms;
    silo::io::motion_landmarks(m, map, lms);
    std::vector<silo::pose_vector> poses;
    silo::io::retarget_frames(silo::standard_body_dimensions(), lms, poses);
    return poses;
}

} // namespace silo::test
