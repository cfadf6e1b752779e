// tools/silo-mocap/retarget_report.hpp - silo-mocap retarget-report in two steps: every
// trial under the inputs evaluated (retarget_trials.cpp), then the report written from
// them (retarget_report.cpp); retarget_command.cpp reads the command line.
#pragma once

#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion_retarget.hpp"

#include "silo/body/body_dimensions.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <numbers>
#include <string>
#include <vector>

namespace silo::cli {

constexpr double rad_to_deg = 180.0 / std::numbers::pi;

// One parameter clamped in one frame (standard dimensions).
struct clamp_event {
    std::uint32_t frame = 0;
    std::uint8_t parameter = 0;
    bool swing = false;      // scaled by the swing-magnitude limit (else: at its own bound)
    double raw_deg = 0;      // the value before clamping (swing: |w| of the pair)
    double excess_deg = 0;   // how far beyond the bound (swing: |w| - swing_limit)
};

struct trial_result {
    std::string name;   // path relative to its input folder
    std::string family; // BVH folder name, or "asf-amc"
    std::string input;                // the input (file or folder) it was found under
    std::vector<std::string> also_in; // other inputs holding a byte-identical copy (not evaluated again)
    std::size_t frames = 0;
    silo::io::unit_scale units;
    double standard_scale = 0;
    silo::io::roundtrip_error fitted, standard;
    std::size_t clamped_frames = 0; // frames with any parameter clamped (standard dimensions)
    std::size_t clamped_glitch_frames = 0; // of those, frames inside a data glitch
    double left_is_left = 0;
    std::vector<clamp_event> clamps;
    std::vector<silo::io::frame_span> glitches; // found by find_landmark_glitches or named by --glitch
    std::vector<bool> in_glitch;
    // Per part: the largest swing magnitude |w| before clamping outside glitches (radians), and its frame.
    std::array<double, silo::body_part_count> max_swing{};
    std::array<std::size_t, silo::body_part_count> max_swing_frame{};
    std::array<std::vector<double>, silo::body_part_count> swing_values; // every frame outside glitches
};

// A glitch named on the command line (--glitch TRIAL[:FIRST-LAST]): frames the jump
// detector cannot see, e.g. a joint that drifts away and back.
struct named_glitch {
    std::string trial;
    silo::io::frame_span frames{0, static_cast<std::size_t>(-1)};
};

/// TRIAL or TRIAL:FIRST-LAST, as --glitch takes it.  @return false if it is neither
bool parse_glitch(const std::string& s, named_glitch& out);

/// The other component of the swing a parameter belongs to, or the parameter itself.
std::size_t swing_partner(std::size_t i);

/// Every trial found under the inputs (files or folders), evaluated; byte-identical files once.
struct retarget_survey {
    std::vector<trial_result> results;
    std::map<std::string, silo::io::mocap_landmark_map> family_maps; // first file of each family
    std::map<std::string, std::string> family_example;
    std::vector<std::string> failures; // why a file could not be used
};
retarget_survey survey_trials(const std::vector<std::string>& inputs, const std::vector<named_glitch>& named);

/// The report (markdown); `made_by` is the command line that made it.
std::string retarget_report_markdown(const retarget_survey& survey, const std::vector<std::string>& inputs,
                                     const std::string& made_by);

/// --clamps-csv: one row per clamped parameter and frame.
std::string clamp_csv(const std::vector<trial_result>& results);

} // namespace silo::cli
