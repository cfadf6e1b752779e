// silo-mocap retarget / retarget-report: motions as body-model poses (paper §2.2).
//
//   silo-mocap retarget FILE [--asf SKEL.asf] [--fit] -o OUT.csv
//       one row per frame: frame, then the 38 pose parameters in index order
//       (angles in radians; image_tx, image_ty = 0 and image_scale = 1, the
//       standard placement).  --fit: on body dimensions fitted to the file's
//       skeleton instead of the standard 1.75 m figure.
//   silo-mocap retarget-report MOCAP... -o REPORT.md
//       for every BVH and AMC file under MOCAP (files or folders): the joint that
//       carries each landmark, and the round-trip error of the retargeting
//       with fitted and with standard body dimensions (silo/io/motion_retarget.hpp
//       says exactly how it is measured).
// main.cpp dispatches argv[1] == "retarget" / "retarget-report" here, with argv
// unchanged (argv[1] is the command name); declared in retarget_command.hpp.
#include "retarget_command.hpp"

#include "common/cli.hpp"

#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion.hpp"
#include "silo/io/motion_retarget.hpp"

#include "silo/body/body_dimensions.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace {

constexpr const char* tool = "silo-mocap";

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

struct trial_result {
    std::string name;   // path relative to its input folder
    std::string family; // BVH folder name, or "asf-amc"
    std::size_t frames = 0;
    silo::io::unit_scale units;
    double standard_scale = 0;
    silo::io::roundtrip_error fitted, standard;
    std::size_t clamped_frames = 0; // frames with any parameter clamped (standard dimensions)
    double left_is_left = 0;
};

// Everything about one file; returns false (with a message) when it cannot be used.
bool evaluate(const std::string& path, const std::string& name, const std::string& family, trial_result& out,
              silo::io::mocap_landmark_map& map, std::string& error) {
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
    for (const auto& rep : reports) out.clamped_frames += rep.clamped != 0 ? 1 : 0;
    return true;
}

std::string family_of(const std::filesystem::path& file) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".amc") return "asf-amc";
    return file.parent_path().filename().string();
}

std::string error_cell(const silo::io::roundtrip_error& e) {
    return fmt("%.2f", e.mean_cm) + " | " + fmt("%.2f", e.p99_cm) + " | " + fmt("%.2f", e.max_cm) + " (" +
           std::string(silo::point_names[silo::index(e.worst_point)]) + " @" + std::to_string(e.worst_frame) + ")";
}

} // namespace

int run_retarget(int argc, char** argv) {
    std::string file, asf, out;
    bool fit = false;
    for (int i = 2; i < argc; ++i) {
        const std::string s = argv[i];
        if ((s == "--asf" || s == "-o" || s == "--output") && i + 1 >= argc)
            return silo::cli::usage_error(tool, "option " + s + " needs a value");
        if (s == "--asf") {
            asf = argv[++i];
        } else if (s == "-o" || s == "--output") {
            out = argv[++i];
        } else if (s == "--fit") {
            fit = true;
        } else if (!s.empty() && s[0] == '-') {
            return silo::cli::usage_error(tool, "unknown option '" + s + "'");
        } else if (file.empty()) {
            file = s;
        } else {
            return silo::cli::usage_error(tool, "more than one input file ('" + file + "' and '" + s + "')");
        }
    }
    if (file.empty()) return silo::cli::usage_error(tool, "retarget: missing input FILE");
    if (out.empty()) return silo::cli::usage_error(tool, "retarget: missing -o OUT.csv");

    silo::io::motion m;
    silo::io::mocap_file_options o;
    o.asf_path = asf;
    if (const silo::io::parse_result r = silo::io::read_mocap_file(file, m, o); !r)
        return silo::cli::fail(tool, r.description());
    silo::io::mocap_landmark_map map;
    std::string error;
    if (!silo::io::map_landmarks(m, map, error))
        return silo::cli::fail(tool, error, "the landmark names each family uses are listed in docs/body-model.md");
    std::vector<silo::landmark_set> frames;
    silo::io::motion_landmarks(m, map, frames);
    const silo::io::unit_scale units = silo::io::motion_unit_scale(m, frames);
    const silo::body_dimensions dims =
        fit ? silo::io::fit_body_dimensions(frames, units.meters_per_unit) : silo::standard_body_dimensions();
    std::vector<silo::pose_vector> poses;
    std::vector<silo::retarget_report> reports;
    silo::io::retarget_frames(dims, frames, poses, &reports);

    std::string csv = "frame";
    for (std::string_view n : silo::pose_parameter_names) {
        csv += ',';
        csv += n;
    }
    csv += '\n';
    std::size_t clamped_frames = 0;
    for (std::size_t f = 0; f < poses.size(); ++f) {
        csv += std::to_string(f);
        for (int i = 0; i < static_cast<int>(silo::pose_parameter_count); ++i) {
            csv += ',';
            silo::cli::append_double(csv, poses[f][i]);
        }
        csv += '\n';
        clamped_frames += reports[f].clamped != 0 ? 1 : 0;
    }
    if (!silo::cli::write_file_atomic(out, csv, error)) return silo::cli::fail(tool, error);
    std::fprintf(stderr, "%s: %zu frames -> %s (%s dimensions; %zu frames had a parameter clamped into its range)\n",
                 tool, poses.size(), out.c_str(), fit ? "fitted" : "standard", clamped_frames);
    return 0;
}

int run_retarget_report(int argc, char** argv) {
    std::vector<std::string> inputs;
    std::string out;
    for (int i = 2; i < argc; ++i) {
        const std::string s = argv[i];
        if (s == "-o" || s == "--output") {
            if (i + 1 >= argc) return silo::cli::usage_error(tool, "option " + s + " needs a value");
            out = argv[++i];
        } else if (!s.empty() && s[0] == '-') {
            return silo::cli::usage_error(tool, "unknown option '" + s + "'");
        } else {
            inputs.push_back(s);
        }
    }
    if (inputs.empty()) return silo::cli::usage_error(tool, "retarget-report: missing MOCAP files or folders");
    if (out.empty()) return silo::cli::usage_error(tool, "retarget-report: missing -o REPORT.md");

    namespace fs = std::filesystem;
    std::vector<trial_result> results;
    std::map<std::string, silo::io::mocap_landmark_map> family_maps; // first file of each family
    std::map<std::string, std::string> family_example;
    std::vector<std::string> failures;
    for (const std::string& input : inputs) {
        const fs::path root = fs::is_directory(input) ? fs::path(input) : fs::path(input).parent_path();
        const std::vector<std::string> files = silo::io::expand_mocap_paths({input});
        silo::cli::progress bar("retarget-report " + input, files.size(), false);
        for (std::size_t k = 0; k < files.size(); ++k) {
            bar.update(k);
            const fs::path p(files[k]);
            const std::string name = p.lexically_relative(root).generic_string();
            trial_result t;
            silo::io::mocap_landmark_map map;
            std::string error;
            if (!evaluate(files[k], name, family_of(p), t, map, error)) {
                failures.push_back(error);
                continue;
            }
            if (!family_maps.count(t.family)) {
                family_maps[t.family] = map;
                family_example[t.family] = name;
            }
            results.push_back(std::move(t));
        }
    }

    std::string md;
    md += "# Retargeting round trip on the shared CMU motion capture\n\n";
    md += "Made by:\n\n```\nsilo-mocap retarget-report";
    for (const std::string& in : inputs) md += " " + in;
    md += " -o " + out + "\n```\n\n";
    md += "Every frame of every trial is retargeted to the 38 pose parameters "
          "(`include/silo/body/retarget.hpp`), the pose is put through forward kinematics "
          "(`include/silo/body/body_model.hpp`), and the model's 20 points of interest are compared "
          "with the trial's landmarks (`formats/include/silo/io/mocap_landmarks.hpp`).\n\n"
          "Normalisation: both point sets have their pelvis at the origin (the pelvis error is 0 by "
          "construction and is left out); the landmarks are multiplied by a scale s (metres per file unit). "
          "Errors are 3-D distances in cm; mean and 99th percentile over all frames x 19 points, and the "
          "maximum with the point and frame where it occurs (frames count from 0).\n\n"
          "* **fitted**: the model's segment lengths and torso template fitted to the trial "
          "(`silo::io::fit_body_dimensions`, medians over the trial); s = the format's `meters_per_unit` "
          "(ASF `:units`), or, for BVH, which does not say (marked `*`), the ratio of the standard model's "
          "kinematic height (legs + mid-hip to neck + neck to top of head) to the figure's median one. "
          "This measures the angle representation; what remains is the rigid torso (a captured spine "
          "bends, the model's torso does not), clamping into the range of motion, and glitches in the data.\n"
          "* **standard**: the standard 1.75 m body (`silo::standard_body_dimensions`), the library's; "
          "s = the kinematic-height ratio, so the figure is as tall as the model. This adds the difference "
          "between the trial's proportions and the standard ones.\n\n";
    md += "| trial | family | frames | m/unit | fitted: mean | p99 | max cm (point @frame) | standard: mean | p99 | "
          "max cm (point @frame) | frames clamped | left check |\n";
    md += "|---|---|---:|---:|---:|---:|---|---:|---:|---|---:|---:|\n";
    double sum_fitted = 0, sum_standard = 0;
    std::size_t sum_frames = 0;
    for (const trial_result& t : results) {
        md += "| " + t.name + " | " + t.family + " | " + std::to_string(t.frames) + " | " +
              fmt("%.4f", t.units.meters_per_unit) + (t.units.estimated ? "*" : "") + " | " + error_cell(t.fitted) +
              " | " + error_cell(t.standard) + " | " + std::to_string(t.clamped_frames) + " | " +
              fmt("%.2f", t.left_is_left) + " |\n";
        sum_fitted += t.fitted.mean_cm * static_cast<double>(t.frames);
        sum_standard += t.standard.mean_cm * static_cast<double>(t.frames);
        sum_frames += t.frames;
    }
    if (sum_frames > 0) {
        md += "\nAll " + std::to_string(results.size()) + " trials, " + std::to_string(sum_frames) +
              " frames: mean " + fmt("%.2f", sum_fitted / static_cast<double>(sum_frames)) + " cm fitted, " +
              fmt("%.2f", sum_standard / static_cast<double>(sum_frames)) + " cm standard.\n";
    }
    md += "\n\"frames clamped\": frames in which at least one parameter was outside its range and was "
          "clamped (standard dimensions). \"left check\": mean cosine between the skeleton's left-right "
          "axis and the performer's left (up x forward, forward from the feet); 1 = left is the "
          "performer's left, negative = mirrored.\n";

    md += "\n## Which joint carries each landmark\n\nOne trial per family (the first one found); "
          "\"rigid on J\" is a point that moves with joint J, placed from the rest pose.\n\n";
    md += "| landmark |";
    std::string sep = "|---|";
    for (const auto& [family, map] : family_maps) {
        md += " " + family + " (" + family_example[family] + ") |";
        sep += "---|";
    }
    md += "\n" + sep + "\n";
    auto row = [&](std::string_view label, auto&& get) {
        md += "| " + std::string(label) + " |";
        for (const auto& [family, map] : family_maps) md += " " + get(map) + " |";
        md += "\n";
    };
    for (std::size_t i = 0; i < silo::point_count; ++i)
        row(silo::point_names[i], [i](const silo::io::mocap_landmark_map& m) { return m.points[i].description; });
    row("(skull)", [](const silo::io::mocap_landmark_map& m) { return m.has_skull ? m.skull.description : "-"; });
    row("(face)", [](const silo::io::mocap_landmark_map& m) { return m.has_face ? m.face.description : "-"; });
    row("(l thumb)", [](const silo::io::mocap_landmark_map& m) { return m.has_thumb[0] ? m.thumb[0].description : "-"; });
    row("(r thumb)", [](const silo::io::mocap_landmark_map& m) { return m.has_thumb[1] ? m.thumb[1].description : "-"; });

    if (!failures.empty()) {
        md += "\n## Files that could not be retargeted\n\n";
        for (const std::string& f : failures) md += "* " + f + "\n";
    }
    std::string error;
    if (!silo::cli::write_file_atomic(out, md, error)) return silo::cli::fail(tool, error);
    std::fprintf(stderr, "%s: %zu trials -> %s%s\n", tool, results.size(), out.c_str(),
                 failures.empty() ? "" : " (some files failed: see the report)");
    return failures.empty() ? 0 : 1;
}
