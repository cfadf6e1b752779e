// silo-mocap: inspect motion-capture files, export world joint positions,
// and retarget motions onto silo's 15-part body model.
//
//   silo-mocap info FILE [--asf SKEL.asf] [--json]
//   silo-mocap positions FILE [--asf SKEL.asf] -o OUT.json
//   silo-mocap retarget FILE [--asf SKEL.asf] -o OUT.csv
//   silo-mocap retarget-report MOCAP... [--glitch TRIAL[:FIRST-LAST]]... -o REPORT.md [--clamps-csv CLAMPS.csv]
//   silo-mocap body FILE [--asf SKEL.asf] [-o BODY.json]
//
// FILE is a BVH file or a CMU AMC file (its ASF skeleton is found beside it,
// or given with --asf).
#include "common/cli.hpp"
#include "common/cli_options.hpp"

#include "silo/io/body_json.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion.hpp"
#include "silo/io/motion_retarget.hpp"

#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "retarget_command.hpp"

namespace {

constexpr const char* tool = "silo-mocap";

} // namespace

void print_help() {
    std::printf(
        "silo-mocap - inspect motion capture, export joint positions, retarget to the body model\n"
        "\n"
        "Usage:\n"
        "  silo-mocap info FILE [--asf SKEL.asf] [--json]\n"
        "      format, joints, frames, frame rate, duration, units and the root-OFFSET rule\n"
        "  silo-mocap positions FILE [--asf SKEL.asf] -o OUT.json\n"
        "      world position of every joint and end site in every frame, in the file's units:\n"
        "      {\"joints\":[...], \"parents\":[...], \"frame_time\":..., \"num_frames\":..., \"frames\":[[[x,y,z],...],...]}\n"
        "  silo-mocap retarget FILE [--asf SKEL.asf] -o OUT.csv\n"
        "      the motion as body-model parameter vectors (frame, 38 parameters) per frame\n"
        "  silo-mocap retarget-report MOCAP... [--glitch TRIAL[:FIRST-LAST]]... -o REPORT.md [--clamps-csv CLAMPS.csv]\n"
        "      round-trip error of the retargeting for every trial (mean and max, cm), and how often each\n"
        "      parameter is clamped into its range of motion (frames; degrees beyond the bound at the\n"
        "      50th/95th percentile and max; data glitches counted apart: jumps found in the landmarks, and\n"
        "      the frames named by --glitch, TRIAL as the report names it); byte-identical files count once;\n"
        "      --clamps-csv writes one row per clamped parameter and frame\n"
        "  silo-mocap body FILE [--asf SKEL.asf] [-o BODY.json]\n"
        "      the performer's body: the skeleton's segment lengths and torso points as the body model's\n"
        "      proportions (fractions of the kinematic height; the JSON silo-track --body and silo-render --body\n"
        "      read), on stdout or in BODY.json\n"
        "\n"
        "FILE is .bvh, or a CMU .amc whose .asf skeleton lies beside it (02_01.amc -> 02.asf) or is given with --asf.\n"
        "\n"
        "Examples:\n"
        "  silo-mocap info walk.bvh\n"
        "  silo-mocap info 02_01.amc --json\n"
        "  silo-mocap positions 16_15.bvh -o 16_15-positions.json\n"
        "  silo-mocap body 16_15.amc -o 16_15-body.json\n"
        "  silo-mocap retarget-report ../shared/data/mocap data/mocap data/eval/mocap -o roundtrip.md\n");
}

namespace {

struct common_args {
    std::string file, asf, out;
    bool json = false;
};

// Parses FILE [--asf X] [-o X] [--json] after the command name (argv[1]).
// @return nothing to go on, or the exit code (the help or a usage error printed)
std::optional<int> parse_common(int argc, char** argv, common_args& a) {
    silo::cli::tool_app app;
    silo::cli::add_string(app, "--asf", a.asf);
    silo::cli::add_string(app, "-o,--output", a.out);
    silo::cli::add_flag(app, "--json", a.json);
    std::vector<std::string> files;
    if (auto rc = silo::cli::parse(app, tool, argc - 1, argv + 1, print_help, &files)) return rc;
    if (files.size() > 1)
        return silo::cli::usage_error(tool, "more than one input file ('" + files[0] + "' and '" + files[1] + "')");
    if (files.empty()) return silo::cli::usage_error(tool, "missing input FILE");
    a.file = files[0];
    return std::nullopt;
}

int load(const common_args& a, silo::io::motion& m) {
    silo::io::mocap_file_options o;
    o.asf_path = a.asf;
    const silo::io::parse_result r = silo::io::read_mocap_file(a.file, m, o);
    if (!r) {
        std::fprintf(stderr, "%s: error: %s\n", tool, r.description().c_str());
        return 1;
    }
    return 0;
}

int cmd_info(int argc, char** argv) {
    common_args a;
    if (auto rc = parse_common(argc, argv, a)) return *rc;
    silo::io::motion m;
    if (int rc = load(a, m)) return rc;
    std::size_t end_sites = 0;
    for (const auto& j : m.joints) end_sites += j.end_site ? 1 : 0;
    const double fps = m.frame_time > 0 ? 1.0 / m.frame_time : 0;
    const char* format = m.format == silo::io::motion_format::bvh ? "bvh" : "asf/amc";
    const char* rule = m.root_rule == silo::io::root_offset_rule::add ? "add" : "ignore";
    if (a.json) {
        std::string s = "{\"file\": ";
        silo::cli::append_json_string(s, a.file);
        s += ", \"format\": ";
        silo::cli::append_json_string(s, format);
        s += ", \"joints\": " + std::to_string(m.joints.size() - end_sites);
        s += ", \"end_sites\": " + std::to_string(end_sites);
        s += ", \"channels\": " + std::to_string(m.channel_count);
        s += ", \"frames\": " + std::to_string(m.frame_count);
        s += ", \"frame_time\": ";
        silo::cli::append_double(s, m.frame_time);
        s += ", \"fps\": ";
        silo::cli::append_double(s, fps, 6);
        s += ", \"duration_s\": ";
        silo::cli::append_double(s, m.frame_time * double(m.frame_count), 6);
        s += ", \"meters_per_unit\": ";
        silo::cli::append_double(s, m.meters_per_unit);
        s += ", \"units\": ";
        silo::cli::append_json_string(s, m.units);
        s += ", \"root\": ";
        silo::cli::append_json_string(s, m.joints.empty() ? "" : m.joints[0].name);
        s += ", \"root_offset\": ";
        silo::cli::append_json_string(s, rule);
        s += ", \"root_offset_reason\": ";
        silo::cli::append_json_string(s, m.root_rule_reason);
        s += "}\n";
        std::fputs(s.c_str(), stdout);
        return 0;
    }
    std::printf("file        %s\n", a.file.c_str());
    std::printf("format      %s\n", format);
    std::printf("joints      %zu (+ %zu end sites), root '%s'\n", m.joints.size() - end_sites, end_sites,
                m.joints.empty() ? "" : m.joints[0].name.c_str());
    std::printf("channels    %zu per frame\n", m.channel_count);
    std::printf("frames      %zu\n", m.frame_count);
    std::printf("frame time  %.9g s (%.6g fps)\n", m.frame_time, fps);
    std::printf("duration    %.3f s\n", m.frame_time * double(m.frame_count));
    if (m.meters_per_unit > 0)
        std::printf("units       %s (%.6g m per unit)\n", m.units.c_str(), m.meters_per_unit);
    else
        std::printf("units       %s\n", m.units.empty() ? "not stated by the format" : m.units.c_str());
    std::printf("root offset %s: %s\n", rule, m.root_rule_reason.c_str());
    return 0;
}

int cmd_positions(int argc, char** argv) {
    common_args a;
    if (auto rc = parse_common(argc, argv, a)) return *rc;
    if (a.out.empty()) return silo::cli::usage_error(tool, "positions needs -o OUT.json");
    silo::io::motion m;
    if (int rc = load(a, m)) return rc;
    std::string s;
    s.reserve(m.frame_count * m.joints.size() * 36 + 4096);
    s += "{\"source\": ";
    silo::cli::append_json_string(s, a.file);
    s += ",\n \"root_offset\": ";
    silo::cli::append_json_string(s, m.root_rule == silo::io::root_offset_rule::add ? "add" : "ignore");
    s += ",\n \"joints\": [";
    for (std::size_t j = 0; j < m.joints.size(); ++j) {
        if (j) s += ", ";
        silo::cli::append_json_string(s, m.joints[j].name);
    }
    s += "],\n \"parents\": [";
    for (std::size_t j = 0; j < m.joints.size(); ++j) {
        if (j) s += ", ";
        s += std::to_string(m.joints[j].parent);
    }
    s += "],\n \"end_site\": [";
    for (std::size_t j = 0; j < m.joints.size(); ++j) {
        if (j) s += ", ";
        s += m.joints[j].end_site ? "true" : "false";
    }
    s += "],\n \"frame_time\": ";
    silo::cli::append_double(s, m.frame_time);
    s += ",\n \"num_frames\": " + std::to_string(m.frame_count);
    s += ",\n \"frames\": [\n";
    std::vector<Eigen::Isometry3d> world(m.joints.size());
    std::vector<Eigen::Vector3d> pos(m.joints.size());
    silo::cli::progress bar("positions", m.frame_count, false);
    for (std::size_t f = 0; f < m.frame_count; ++f) {
        silo::io::joint_positions(m, f, pos, world);
        s += f ? ",\n  [" : "  [";
        for (std::size_t j = 0; j < pos.size(); ++j) {
            s += j ? ", [" : "[";
            for (int k = 0; k < 3; ++k) {
                if (k) s += ", ";
                silo::cli::append_double(s, pos[j][k], 8);
            }
            s += ']';
        }
        s += ']';
        bar.update(f + 1);
    }
    bar.finish();
    s += "\n ]}\n";
    std::string err;
    if (!silo::cli::write_file_atomic(a.out, s, err)) return silo::cli::fail(tool, err);
    std::fprintf(stderr, "%s: wrote %zu frames x %zu joints to %s\n", tool, m.frame_count, m.joints.size(),
                 a.out.c_str());
    return 0;
}

int cmd_body(int argc, char** argv) {
    common_args a;
    if (auto rc = parse_common(argc, argv, a)) return *rc;
    silo::io::motion m;
    if (int rc = load(a, m)) return rc;
    silo::io::mocap_landmark_map map;
    std::string err;
    if (!silo::io::map_landmarks(m, map, err)) return silo::cli::fail(tool, err);
    std::vector<silo::landmark_set> lms;
    silo::io::motion_landmarks(m, map, lms);
    if (lms.empty()) return silo::cli::fail(tool, a.file + ": no frames");
    const silo::io::unit_scale us = silo::io::motion_unit_scale(m, lms);
    const silo::body_dimensions dims = silo::io::fit_body_dimensions(lms, us.meters_per_unit);
    silo::body_proportions p = silo::measure_proportions(dims);
    // Stature: the standing height in the standard figure's ratio to the kinematic height.
    const silo::body_dimensions std_dims = silo::standard_body_dimensions();
    p.stature = silo::kinematic_height(dims) * std_dims.stature / silo::kinematic_height(std_dims);
    const std::string json = silo::io::body_proportions_json(p) + "\n";
    if (a.out.empty()) {
        std::fputs(json.c_str(), stdout);
        return 0;
    }
    if (!silo::cli::write_file_atomic(a.out, json, err)) return silo::cli::fail(tool, err);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
        print_help();
        return argc < 2 ? 2 : 0;
    }
    const std::string cmd = argv[1];
    if (cmd == "info") return cmd_info(argc, argv);
    if (cmd == "positions") return cmd_positions(argc, argv);
    if (cmd == "retarget") return run_retarget(argc, argv);
    if (cmd == "retarget-report") return run_retarget_report(argc, argv);
    if (cmd == "body") return cmd_body(argc, argv);
    return silo::cli::usage_error(tool, "unknown command '" + cmd + "' (expected info, positions"
                                        ", retarget, retarget-report, body"
                                        ")");
}
