// silo-gltf: convert a motion-capture file (BVH, CMU ASF/AMC) or a tracked clip
// (silo-track's poses.csv) into an animated glTF 2.0 figure for Blender,
// three.js or any glTF viewer, and a tracked clip also into BVH.
//
//   silo-gltf MOCAP -o OUT.glb [--gltf] [--asf SKEL.asf] [--every K] [--scale S]
//   silo-gltf poses.csv [-o OUT.glb] [--gltf] [--bvh OUT.bvh] [--fps F]
//
// In: any file read_mocap_file reads, or a .csv (read_poses_csv).  Out: OUT.glb,
// or OUT.gltf + OUT.bin (a skinned figure, one node per joint, one LINEAR
// animation; see silo/io/gltf_export.hpp and silo/io/track_export.hpp), and
// OUT.bvh, written atomically.
// Exit status: 0 written, 1 the input could not be read or the output not
// written (nothing is left behind), 2 bad usage.
#include "common/cli.hpp"
#include "common/cli_options.hpp"

#include "silo/io/gltf_export.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/motion.hpp"
#include "silo/io/track_export.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace {

constexpr const char* tool = "silo-gltf";

void print_help() {
    std::printf(
        "silo-gltf - motion capture (BVH, CMU ASF/AMC) or a tracked clip (poses.csv) to an\n"
        "animated glTF 2.0 figure (and a tracked clip to BVH)\n"
        "\n"
        "Usage:\n"
        "  silo-gltf MOCAP -o OUT.glb [--gltf] [--asf SKEL.asf] [--every K] [--scale S]\n"
        "            [--fps F] [--no-mesh] [--quiet]\n"
        "  silo-gltf POSES.csv [-o OUT.glb] [--gltf] [--bvh OUT.bvh] [--fps F] [--no-mesh] [--quiet]\n"
        "\n"
        "Writes one node per joint, a skinned mesh (a capsule along every bone, or the body\n"
        "model's parts for a poses.csv; left side blue, right side red) and one animation at\n"
        "the frame times.  A poses.csv (silo-track's output: frame + 38 pose parameters) moves\n"
        "in metres: the image motion of the pelvis divided by the clip's median image scale,\n"
        "Y up, feet on y = 0 at the first frame, facing the viewer (+Z) at zero yaw.\n"
        "\n"
        "Options:\n"
        "  -o, --output OUT  the .glb to write; with --gltf (or a name ending in .gltf)\n"
        "                    OUT.gltf plus OUT.bin beside it\n"
        "  --gltf            JSON .gltf + .bin instead of one binary .glb\n"
        "  --asf SKEL.asf    skeleton of an .amc (default: beside it, 02_01.amc -> 02.asf)\n"
        "  --every K         keep every K-th frame (default 1: all)\n"
        "  --scale S         metres per file unit (default: the file's unit when it says, as\n"
        "                    ASF does, else 1); CMU BVH conversions: 0.056444\n"
        "  --fps F           frame rate of an .amc (default 120, CMU's capture rate) or of a\n"
        "                    poses.csv (default 25, the CASIA-B and PAL video rate)\n"
        "  --bvh OUT.bvh     (poses.csv only) also the clip as BVH: the body model's skeleton,\n"
        "                    metres, Zrotation Xrotation Yrotation; -o may then be left out\n"
        "  --no-mesh         the skeleton and its animation only\n"
        "  --quiet           no summary line\n"
        "  -h, --help        this help\n"
        "\n"
        "Examples:\n"
        "  silo-gltf walk.bvh -o walk.glb --scale 0.056444\n"
        "  silo-gltf 09_06.amc -o run.gltf                  # 09.asf beside it; metres from the ASF\n"
        "  silo-gltf 02_01.amc --asf skeletons/02.asf -o walk.glb --every 4\n"
        "  silo-gltf out/poses.csv -o out/track.glb --bvh out/track.bvh --fps 25\n"
        "\n"
        "Open the result in Blender (File > Import > glTF 2.0) or any glTF viewer.\n");
}

bool ends_with_nocase(const std::string& s, std::string_view suffix) {
    if (s.size() < suffix.size()) return false;
    for (std::size_t i = 0; i < suffix.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
    return true;
}

bool parse_positive(const std::string& s, double& out) {
    const char* end = s.data() + s.size();
    const auto r = std::from_chars(s.data(), end, out);
    return r.ec == std::errc() && r.ptr == end && std::isfinite(out) && out > 0;
}

bool parse_count(const std::string& s, std::size_t& out) {
    const char* end = s.data() + s.size();
    const auto r = std::from_chars(s.data(), end, out);
    return r.ec == std::errc() && r.ptr == end && out > 0;
}

// Height of the figure in frame 0 (file units): the extent of its joints.
double figure_size(const silo::io::motion& m) {
    const std::vector<Eigen::Vector3d> p = silo::io::joint_positions(m, 0);
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3d& v : p) box.extend(v);
    return box.sizes().maxCoeff();
}

// poses.csv -> glTF and/or BVH.
int convert_track(const std::string& input, const std::string& out, const std::string& bvh_out, bool gltf,
                  bool mesh, double fps, bool quiet) {
    silo::io::track_motion t;
    t.fps = fps;
    if (const silo::io::parse_result r = silo::io::read_poses_csv_file(input, t.poses, t.frame_numbers); !r)
        return silo::cli::fail(tool, r.description(), "expected silo-track's poses.csv: a header 'frame,torso_yaw,...' "
                                                      "and one line per frame");
    if (t.poses.empty()) return silo::cli::fail(tool, input + ": no poses (only the header)");
    std::string error;
    // Refuse what BVH cannot hold (a gap in the frames) before anything is written.
    if (silo::io::motion check; !bvh_out.empty() && !silo::io::track_to_motion(t, check, error))
        return silo::cli::fail(tool, input + ": " + error);
    if (!out.empty()) {
        silo::io::track_gltf_options go;
        go.container = gltf ? silo::io::gltf_container::gltf_with_bin : silo::io::gltf_container::glb;
        go.animation_name = std::filesystem::path(input).stem().string();
        go.mesh = mesh;
        if (!silo::io::write_track_gltf(t, out, go, error)) return silo::cli::fail(tool, error);
    }
    if (!bvh_out.empty() && !silo::io::write_track_bvh(t, bvh_out, {}, error)) return silo::cli::fail(tool, error);
    if (!quiet) {
        const std::size_t first = t.frame_numbers.front(), last = t.frame_numbers.back();
        const Eigen::Vector3d end = silo::io::track_root_position(t, t.poses.size() - 1) -
                                    silo::io::track_root_position(t, 0);
        std::string outputs = out.empty() ? bvh_out : out + (gltf ? " (+ .bin)" : "");
        if (!out.empty() && !bvh_out.empty()) outputs += ", " + bvh_out;
        std::printf("%s: %zu poses (frames %zu..%zu), %.3g s at %g fps, %.3g px per metre, pelvis moves %.3g m\n",
                    outputs.c_str(), t.poses.size(), first, last, double(last - first) / fps, fps,
                    silo::io::track_reference_scale(t), end.norm());
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    std::string input, out, asf, bvh_out;
    bool gltf = false, quiet = false, mesh = true, fps_given = false;
    silo::io::motion_gltf_options o;
    double fps = 120;
    silo::cli::tool_app app;
    silo::cli::add_string(app, "-o,--output", out);
    silo::cli::add_string(app, "--asf", asf);
    silo::cli::add_value(app, "--every", [&o](const std::string& v) {
        if (!parse_count(v, o.every)) throw silo::cli::usage_failure("--every needs a whole number >= 1, not '" + v + "'");
    });
    silo::cli::add_value(app, "--scale", [&o](const std::string& v) {
        if (!parse_positive(v, o.scale)) throw silo::cli::usage_failure("--scale needs a positive number, not '" + v + "'");
    });
    silo::cli::add_value(app, "--fps", [&](const std::string& v) {
        if (!parse_positive(v, fps)) throw silo::cli::usage_failure("--fps needs a positive number, not '" + v + "'");
        fps_given = true;
    });
    silo::cli::add_string(app, "--bvh", bvh_out);
    silo::cli::add_flag(app, "--gltf", gltf);
    silo::cli::add_flag(app, "--no-mesh", mesh, false);
    silo::cli::add_flag(app, "-q,--quiet", quiet);
    std::vector<std::string> inputs;
    if (auto rc = silo::cli::parse(app, tool, argc, argv, print_help, &inputs)) return *rc;
    if (inputs.size() > 1)
        return silo::cli::usage_error(tool, "more than one input file ('" + inputs[0] + "' and '" + inputs[1] + "')");
    if (!inputs.empty()) input = inputs[0];
    if (input.empty()) return silo::cli::usage_error(tool, "missing input MOCAP file or poses.csv");
    const bool track = ends_with_nocase(input, ".csv");
    if (!track && !bvh_out.empty())
        return silo::cli::usage_error(tool, "--bvh converts a poses.csv; '" + input + "' is not a .csv");
    if (!bvh_out.empty() && !ends_with_nocase(bvh_out, ".bvh"))
        return silo::cli::usage_error(tool, "the --bvh output must end in .bvh, not '" + bvh_out + "'");
    if (track && (!asf.empty() || o.every != 1 || o.scale != 0))
        return silo::cli::usage_error(tool, "--asf, --every and --scale are for motion-capture input, not a poses.csv");
    if (out.empty() && !(track && !bvh_out.empty()))
        return silo::cli::usage_error(tool, track ? "missing -o OUT.glb (or --bvh OUT.bvh)" : "missing -o OUT.glb");
    if (out.empty()) {
        // --bvh only
    } else if (ends_with_nocase(out, ".gltf")) {
        gltf = true;
    } else if (gltf) {
        return silo::cli::usage_error(tool, "with --gltf the output must end in .gltf (the .bin goes beside it), not '" +
                                                out + "'");
    } else if (!ends_with_nocase(out, ".glb")) {
        return silo::cli::usage_error(tool, "the output must end in .glb (or .gltf), not '" + out + "'");
    }
    if (track) return convert_track(input, out, bvh_out, gltf, mesh, fps_given ? fps : 25.0, quiet);
    if (!silo::io::is_mocap_file_name(input))
        return silo::cli::fail(tool, "'" + input + "' is not a motion-capture file name", "expected a .bvh or .amc file");

    silo::io::mocap_file_options mo;
    mo.asf_path = asf;
    mo.amc_frame_time = 1.0 / fps;
    silo::io::motion m;
    if (const silo::io::parse_result r = silo::io::read_mocap_file(input, m, mo); !r) {
        std::fprintf(stderr, "%s: error: %s\n", tool, r.description().c_str());
        return 1;
    }
    o.bones = mesh;
    o.gltf.container = gltf ? silo::io::gltf_container::gltf_with_bin : silo::io::gltf_container::glb;
    o.gltf.animation_name = std::filesystem::path(input).stem().string();
    std::string error;
    if (!silo::io::export_motion_gltf(m, out, error, o)) return silo::cli::fail(tool, error);

    if (!quiet) {
        const double scale = silo::io::motion_export_scale(m, o);
        const std::size_t frames = (m.frame_count + o.every - 1) / o.every;
        std::size_t end_sites = 0;
        for (const auto& j : m.joints) end_sites += j.end_site ? 1 : 0;
        std::printf("%s: %zu joints + %zu end sites, %zu of %zu frames, %.3g s, %.6g m per unit%s\n", out.c_str(),
                    m.joints.size() - end_sites, end_sites, frames, m.frame_count,
                    double(m.frame_count > 0 ? m.frame_count - 1 : 0) * m.frame_time, scale,
                    gltf ? " (+ .bin)" : "");
        // A common surprise: BVH does not state its unit, so a CMU figure comes out 30 m tall.
        const double height = figure_size(m) * scale;
        if (o.scale == 0 && m.meters_per_unit == 0 && (height > 3.0 || height < 0.5) && height > 0)
            std::fprintf(stderr,
                         "%s: note: %s does not say its length unit; at 1 unit = 1 m the figure is %.3g m tall "
                         "(for a 1.7 m person: --scale %.3g)\n",
                         tool, input.c_str(), height, 1.7 / (height / scale));
    }
    return 0;
}
