// silo-mocap retarget-report, step 1: every trial under the inputs retargeted (fitted and
// standard dimensions), its round-trip error measured and its clamps and glitches found
// (retarget_report.hpp).
#include "retarget_report.hpp"

#include "common/cli.hpp"

#include "silo/io/mocap_file.hpp"
#include "silo/io/motion.hpp"

#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <span>
#include <utility>

namespace silo::cli {

// The other component of the swing a parameter belongs to (pose_parameter_table:
// the two swing parameters of a part), or the parameter itself for non-swings.
std::size_t swing_partner(std::size_t i) {
    const silo::pose_parameter_info& a = silo::pose_parameter_table[i];
    if (a.kind != silo::joint_kind::swing) return i;
    for (std::size_t j = 0; j < silo::pose_angle_count; ++j)
        if (j != i && silo::pose_parameter_table[j].kind == silo::joint_kind::swing &&
            silo::pose_parameter_table[j].part == a.part)
            return j;
    return i;
}

namespace {

void collect_clamps(std::span<const silo::retarget_report> reports, trial_result& out) {
    for (std::size_t f = 0; f < reports.size(); ++f) {
        const silo::retarget_report& r = reports[f];
        for (std::size_t i = 0; i < silo::pose_angle_count && !out.in_glitch[f]; ++i) {
            const std::size_t j = swing_partner(i);
            if (j <= i) continue; // non-swings, and each pair once
            const std::size_t part = silo::index(silo::pose_parameter_table[i].part);
            const double m = std::hypot(r.raw[i], r.raw[j]);
            out.swing_values[part].push_back(m);
            if (m > out.max_swing[part]) {
                out.max_swing[part] = m;
                out.max_swing_frame[part] = f;
            }
        }
        if (r.clamped == 0) continue;
        ++out.clamped_frames;
        if (out.in_glitch[f]) ++out.clamped_glitch_frames;
        for (std::size_t i = 0; i < silo::pose_angle_count; ++i) {
            const std::uint64_t bit = std::uint64_t{1} << i;
            if (!(r.clamped & bit)) continue;
            const silo::pose_parameter_info& info = silo::pose_parameter_table[i];
            const double v = r.raw[i];
            double beyond = std::max({info.min - v, v - info.max, 0.0});
            if (info.kind == silo::joint_kind::twist && beyond > 0) {
                // A twist is an angle: how far it is from the range the short way round
                // (the clamp goes to the bound nearer the previous frame's value instead).
                constexpr double two_pi = 2.0 * std::numbers::pi;
                const double w = info.min + std::fmod(std::fmod(v - info.min, two_pi) + two_pi, two_pi);
                beyond = w <= info.max ? 0.0 : std::min(w - info.max, info.min + two_pi - w);
            }
            if (beyond > 0)
                out.clamps.push_back({static_cast<std::uint32_t>(f), static_cast<std::uint8_t>(i), false, v * rad_to_deg,
                                      beyond * rad_to_deg});
            if (r.swing_limited & bit) {
                const double m = std::hypot(v, r.raw[swing_partner(i)]);
                out.clamps.push_back({static_cast<std::uint32_t>(f), static_cast<std::uint8_t>(i), true, m * rad_to_deg,
                                      (m - silo::swing_limit(info.part)) * rad_to_deg});
            }
        }
    }
}

// Everything about one file; returns false (with a message) when it cannot be used.
bool evaluate(const std::string& path, const std::string& name, const std::string& family,
              const std::vector<named_glitch>& named, trial_result& out, silo::io::mocap_landmark_map& map,
              std::string& error) {
    silo::io::motion m;
    const silo::io::parse_result r = silo::io::read_mocap_file(path, m);
    if (!r) {
        error = r.description();
        return false;
    }
    if (!silo::io::map_landmarks(m, map, error)) return false;
    std::vector<silo::landmark_set> frames;
    silo::io::motion_landmarks(m, map, frames);
    out.name = name;
    out.family = family;
    out.frames = frames.size();
    out.units = silo::io::motion_unit_scale(m, frames);
    out.standard_scale = silo::io::standard_height_scale(frames);
    out.left_is_left = map.left_is_left;
    std::vector<silo::pose_vector> poses;
    const silo::body_dimensions fitted = silo::io::fit_body_dimensions(frames, out.units.meters_per_unit);
    silo::io::retarget_frames(fitted, frames, poses);
    out.fitted = silo::io::measure_roundtrip(fitted, frames, poses, out.units.meters_per_unit);
    const silo::body_dimensions standard = silo::standard_body_dimensions();
    std::vector<silo::retarget_report> reports;
    silo::io::retarget_frames(standard, frames, poses, &reports);
    out.standard = silo::io::measure_roundtrip(standard, frames, poses, out.standard_scale);
    out.glitches = silo::io::find_landmark_glitches(frames, out.standard_scale);
    for (const named_glitch& g : named)
        if (g.trial == name && !frames.empty() && g.frames.first < frames.size())
            out.glitches.push_back({g.frames.first, std::min(g.frames.last, frames.size() - 1)});
    std::sort(out.glitches.begin(), out.glitches.end(),
              [](const silo::io::frame_span& a, const silo::io::frame_span& b) { return a.first < b.first; });
    std::vector<silo::io::frame_span> merged;
    for (const silo::io::frame_span& g : out.glitches) {
        if (!merged.empty() && g.first <= merged.back().last + 1)
            merged.back().last = std::max(merged.back().last, g.last);
        else
            merged.push_back(g);
    }
    out.glitches = std::move(merged);
    out.in_glitch.assign(frames.size(), false);
    for (const silo::io::frame_span& g : out.glitches)
        for (std::size_t f = g.first; f <= g.last && f < frames.size(); ++f) out.in_glitch[f] = true;
    collect_clamps(reports, out);
    return true;
}

std::string family_of(const std::filesystem::path& file) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".amc") return "asf-amc";
    return file.parent_path().filename().string();
}

// Bytes of a file (empty if unreadable: the parser reports the error later).
std::string file_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

} // namespace

bool parse_glitch(const std::string& s, named_glitch& out) {
    const std::size_t colon = s.rfind(':');
    if (colon == std::string::npos) {
        out.trial = s;
        return !s.empty();
    }
    out.trial = s.substr(0, colon);
    const std::string r = s.substr(colon + 1);
    const std::size_t dash = r.find('-');
    const std::string a = r.substr(0, dash), b = dash == std::string::npos ? a : r.substr(dash + 1);
    auto number = [](const std::string& t, std::size_t& v) {
        if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) return false;
        v = static_cast<std::size_t>(std::stoul(t));
        return true;
    };
    return !out.trial.empty() && number(a, out.frames.first) && number(b, out.frames.last) &&
           out.frames.first <= out.frames.last;
}

retarget_survey survey_trials(const std::vector<std::string>& inputs, const std::vector<named_glitch>& named) {
    namespace fs = std::filesystem;
    retarget_survey s;
    std::vector<trial_result>& results = s.results;
    // Byte-identical files (the repository's data/mocap is a copy of shared trials)
    // are evaluated once; the first input that has one names it.
    std::map<std::pair<std::size_t, std::size_t>, std::size_t> seen; // (size, hash) -> index in results
    for (const std::string& input : inputs) {
        const fs::path root = fs::is_directory(input) ? fs::path(input) : fs::path(input).parent_path();
        const std::vector<std::string> files = silo::io::expand_mocap_paths({input});
        silo::cli::progress bar("retarget-report " + input, files.size(), false);
        for (std::size_t k = 0; k < files.size(); ++k) {
            bar.update(k);
            const fs::path p(files[k]);
            const std::string name = p.lexically_relative(root).generic_string();
            const std::string bytes = file_bytes(files[k]);
            const std::pair<std::size_t, std::size_t> key{bytes.size(), std::hash<std::string>{}(bytes)};
            if (const auto it = seen.find(key); it != seen.end() && !bytes.empty()) {
                std::vector<std::string>& also = results[it->second].also_in;
                if (results[it->second].input != input && std::find(also.begin(), also.end(), input) == also.end())
                    also.push_back(input);
                continue;
            }
            trial_result t;
            t.input = input;
            silo::io::mocap_landmark_map map;
            std::string error;
            if (!evaluate(files[k], name, family_of(p), named, t, map, error)) {
                s.failures.push_back(error);
                continue;
            }
            if (!s.family_maps.count(t.family)) {
                s.family_maps[t.family] = map;
                s.family_example[t.family] = name;
            }
            if (!bytes.empty()) seen[key] = results.size();
            results.push_back(std::move(t));
        }
    }
    return s;
}

} // namespace silo::cli
