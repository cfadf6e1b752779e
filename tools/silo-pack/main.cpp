// silo-pack: build a silhouette library (.silo) from motion capture, or
// inspect one.
//
//   silo-pack MOCAP... -o LIB.silo [options]
//   silo-pack --inspect LIB.silo
#include "common/cli.hpp"
#include "common/cli_options.hpp"

#include "silo/io/library_builder.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/silo_file_writer.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/library/silo_file.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

constexpr const char* tool = "silo-pack";

void print_help() {
    std::printf(
        "silo-pack - build a silhouette library from motion capture, or inspect one\n\n"
        "Usage:\n"
        "  silo-pack MOCAP... -o LIB.silo [options]   MOCAP: .bvh or .amc files, or folders of them\n"
        "  silo-pack --inspect LIB.silo                 print the library's figures as JSON (exit 1 if invalid)\n\n"
        "Options:\n"
        "  --threshold MM       keep a pose only if some body point moves more than MM millimetres\n"
        "                       from every pose kept so far (default 50)\n"
        "  --azimuths N         views per elevation, evenly spaced from 0 (default 36: 10-degree steps)\n"
        "  --elevations LIST    comma-separated elevations in degrees (default 0)\n"
        "  --height PX          height of the standard figure in the renders (default 128)\n"
        "  --shape S            normal, thin or heavy (default normal)\n"
        "  --neighbours K       store each pose's K nearest other poses (NBRS table, for silo-track\n"
        "                       --restricted; default 128, 0 = none, at most 256)\n"
        "  --neighbour-threshold MM  only poses within MM millimetres RMS over the 20 body points\n"
        "                       (yaw removed, pelvis at the origin; default 150)\n"
        "  --threads N          worker threads (default: all cores)\n"
        "  --asf SKEL.asf       skeleton for AMC files that have none beside them\n"
        "  --quiet              no progress bar or summary\n"
        "  --motion-stats       only measure frame-to-frame motion of the inputs (the basis of --threshold)\n\n"
        "Examples:\n"
        "  silo-pack data/mocap -o default.silo\n"
        "  silo-pack walk.bvh run.amc --threshold 30 --elevations 0,15 -o walk-run.silo\n"
        "  silo-pack --inspect default.silo\n");
}

int inspect(const std::string& path) {
    silo::io::mapped_file mf;
    std::string err;
    if (!mf.open(path, err)) return silo::cli::fail(tool, err);
    silo::silo_file_view file;
    if (const silo::silo_file_error e = silo::silo_file_view::open(mf.data(), mf.size(), file))
        return silo::cli::fail(tool, silo::io::describe(e, path));
    silo::pose_library_view lib;
    if (const silo::library_error e = silo::pose_library_view::open(file, lib))
        return silo::cli::fail(tool, silo::io::describe(e, path));
    const auto& h = lib.header();
    std::string s = "{\"file\": ";
    silo::cli::append_json_string(s, path);
    s += ", \"poses\": " + std::to_string(h.pose_count);
    s += ", \"views_per_pose\": " + std::to_string(h.views_per_pose);
    s += ", \"views\": " + std::to_string(h.view_count);
    s += ", \"trials\": " + std::to_string(h.trial_count);
    s += ", \"bytes_per_view\": ";
    silo::cli::append_double(s, h.view_count ? double(mf.size()) / h.view_count : 0.0, 6);
    s += ", \"descriptor_bytes\": " + std::to_string(h.descriptor_bytes);
    s += ", \"file_bytes\": " + std::to_string(mf.size());
    s += ", \"render_height_px\": ";
    silo::cli::append_double(s, h.render_height_px, 6);
    s += ", \"prune_threshold_mm\": ";
    silo::cli::append_double(s, h.prune_threshold_m * 1000.0, 6);
    if (!lib.neighbours().empty()) {
        const auto& nb = lib.neighbours();
        std::size_t total = 0, full = 0, none = 0;
        for (std::size_t p = 0; p < h.pose_count; ++p) {
            const std::size_t c = nb.of(p).size();
            total += c;
            full += c == nb.max_neighbours();
            none += c == 0;
        }
        s += ", \"neighbours\": {\"max\": " + std::to_string(nb.max_neighbours()) + ", \"threshold_mm\": ";
        silo::cli::append_double(s, nb.threshold_m() * 1000.0, 6);
        s += ", \"mean\": ";
        silo::cli::append_double(s, h.pose_count ? double(total) / h.pose_count : 0.0, 6);
        s += ", \"poses_full\": " + std::to_string(full) + ", \"poses_without\": " + std::to_string(none) + "}";
    }
    s += ", \"sections\": [";
    for (std::uint32_t i = 0; i < file.section_count(); ++i) {
        const silo::silo_section sec = file.section(i);
        char tag[5] = {char(sec.tag & 0xFF), char((sec.tag >> 8) & 0xFF), char((sec.tag >> 16) & 0xFF), char(sec.tag >> 24), 0};
        s += i ? ", {\"tag\": " : "{\"tag\": ";
        silo::cli::append_json_string(s, tag);
        s += ", \"bytes\": " + std::to_string(sec.size) + ", \"count\": " + std::to_string(sec.count) + "}";
    }
    s += "]";
    if (!lib.metadata().empty()) {
        std::string meta(lib.metadata());
        while (!meta.empty() && (meta.back() == '\n' || meta.back() == ' ')) meta.pop_back();
        s += ", \"metadata\": " + meta; // written by silo-pack as JSON
    }
    s += "}\n";
    std::fputs(s.c_str(), stdout);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    std::vector<std::string> inputs;
    std::string out, inspect_path;
    bool quiet = false, motion_stats = false;
    silo::io::library_build_options o;
    namespace cl = silo::cli;
    constexpr double any = std::numeric_limits<double>::max();
    cl::tool_app app;
    cl::add_string(app, "--inspect", inspect_path, "--inspect needs LIB.silo");
    cl::add_string(app, "-o,--output", out, "-o needs LIB.silo");
    cl::add_number(app, "--threshold", 0, any, "--threshold needs millimetres >= 0", [&o](double mm) { o.prune_threshold_m = mm / 1000.0; });
    cl::add_number(app, "--azimuths", o.azimuth_count, 1, 3600, "--azimuths needs 1..3600");
    cl::add_number(app, "--height", o.render_height_px, 16, 2048, "--height needs 16..2048 pixels");
    cl::add_number(app, "--neighbours", o.neighbours, 0, silo::pose_neighbours_capacity, "--neighbours needs 0..256");
    cl::add_number(app, "--neighbour-threshold", 0, 10000, "--neighbour-threshold needs 0..10000 mm",
                   [&o](double mm) { o.neighbour_threshold_m = mm / 1000.0; });
    cl::add_number(app, "--threads", o.threads, 0, 1024, "--threads needs 0..1024");
    cl::add_value(
        app, "--elevations",
        [&o](const std::string& list) {
            o.elevations_deg.clear();
            std::size_t pos = 0;
            while (pos <= list.size()) {
                const std::size_t comma = list.find(',', pos);
                const std::string item = list.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
                char* end = nullptr;
                const double e = std::strtod(item.c_str(), &end);
                if (item.empty() || !end || *end != '\0' || !(e >= -89 && e <= 89))
                    throw cl::usage_failure("--elevations: '" + item + "' is not an angle in -89..89");
                o.elevations_deg.push_back(e);
                if (comma == std::string::npos) break;
                pos = comma + 1;
            }
        },
        "--elevations needs a list, e.g. 0,15");
    const std::string shape_needs = "--shape needs normal, thin or heavy";
    cl::add_value(
        app, "--shape",
        [&](const std::string& sh) {
            if (sh == "normal") o.shape = silo::body_shape::normal;
            else if (sh == "thin") o.shape = silo::body_shape::thin;
            else if (sh == "heavy") o.shape = silo::body_shape::heavy;
            else throw cl::usage_failure(shape_needs);
        },
        shape_needs);
    cl::add_string(app, "--asf", o.asf_path, "--asf needs SKEL.asf");
    cl::add_flag(app, "-q,--quiet", quiet);
    cl::add_flag(app, "--motion-stats", motion_stats);
    if (auto rc = cl::parse(app, tool, argc, argv, print_help, &inputs)) return *rc;
    if (!inspect_path.empty()) {
        if (!inputs.empty() || !out.empty()) return silo::cli::usage_error(tool, "--inspect takes only LIB.silo");
        return inspect(inspect_path);
    }
    if (inputs.empty()) return silo::cli::usage_error(tool, "no motion-capture input given");
    const std::vector<std::string> files = silo::io::expand_mocap_paths(inputs);
    if (files.empty()) {
        std::string list;
        for (const std::string& in : inputs) list += (list.empty() ? "" : ", ") + in;
        return silo::cli::fail(tool, "no .bvh or .amc files found in " + list);
    }
    if (motion_stats) {
        std::vector<silo::io::frame_motion_stats> st;
        std::string err;
        if (!silo::io::measure_frame_motion(files, o, st, err)) return silo::cli::fail(tool, err);
        std::printf("largest point displacement between consecutive frames, standard 1.75 m figure (mm)\n");
        std::printf("%-44s %7s %8s %8s %8s %12s\n", "file", "fps", "median", "p90", "max", "median@30fps");
        for (const auto& s : st)
            std::printf("%-44s %7.1f %8.1f %8.1f %8.1f %12.1f\n", s.file.c_str(), s.fps, s.median_m * 1000, s.p90_m * 1000,
                        s.max_m * 1000, s.median_m * 1000 * (s.fps > 0 ? s.fps / 30.0 : 1.0));
        return 0;
    }
    if (out.empty()) return silo::cli::usage_error(tool, "missing -o LIB.silo");

    const auto t0 = std::chrono::steady_clock::now();
    std::string stage;
    silo::cli::progress* bar = nullptr;
    silo::cli::progress bars[3] = {silo::cli::progress("reading  ", files.size(), quiet),
                                   silo::cli::progress("pruning  ", 1, quiet), silo::cli::progress("rendering", 1, quiet)};
    (void)bar;
    o.progress = [&](const char* st, std::size_t done, std::size_t total) {
        const int k = std::strcmp(st, "reading") == 0 ? 0 : std::strcmp(st, "pruning") == 0 ? 1 : 2;
        if (stage != st) {
            for (int j = 0; j < k; ++j) bars[j].finish();
            bars[k] = silo::cli::progress(k == 0 ? "reading  " : k == 1 ? "pruning  " : "rendering", total, quiet);
            stage = st;
        }
        bars[k].update(done);
    };
    silo::io::built_library lib;
    std::string err;
    if (!silo::io::build_library(files, o, lib, err)) return silo::cli::fail(tool, err);
    for (auto& b : bars) b.finish();
    const std::vector<unsigned char> bytes = silo::io::serialize_library(lib, o);
    if (!silo::cli::write_file_atomic(out, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), err))
        return silo::cli::fail(tool, err);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!quiet) {
        std::size_t frames = 0;
        for (const auto& t : lib.trials) frames += t.frames;
        std::fprintf(stderr, "%s: %zu trials, %zu frames read, %zu poses kept (threshold %.0f mm)\n", tool,
                     lib.trials.size(), frames, lib.poses.size(), o.prune_threshold_m * 1000);
        for (const auto& t : lib.trials)
            std::fprintf(stderr, "  %-40s %6zu frames  %5zu poses kept\n", t.file.c_str(), t.frames, t.poses_kept);
        std::fprintf(stderr, "%s: %zu views (%zu per pose), %.1f bytes per view, %zu bytes in %s\n", tool, lib.views.size(),
                     lib.directions.size(), lib.views.empty() ? 0.0 : double(bytes.size()) / double(lib.views.size()),
                     bytes.size(), out.c_str());
        if (lib.clipped_views || lib.empty_views)
            std::fprintf(stderr, "%s: warning: %zu views touched the render border, %zu were empty\n", tool, lib.clipped_views,
                         lib.empty_views);
        if (lib.neighbour_header.max_neighbours) {
            std::size_t total = 0;
            const std::size_t w = 1 + lib.neighbour_header.max_neighbours;
            for (std::size_t p = 0; p < lib.poses.size(); ++p) total += lib.neighbour_rows[p * w];
            std::fprintf(stderr, "%s: neighbour table: up to %u poses within %.0f mm RMS, %.1f on average\n", tool,
                         lib.neighbour_header.max_neighbours, o.neighbour_threshold_m * 1000,
                         lib.poses.empty() ? 0.0 : double(total) / double(lib.poses.size()));
        }
        std::fprintf(stderr, "%s: %.2f s (reading %.2f, pruning %.2f, rendering %.2f, neighbours %.3f; %u threads)\n", tool, secs,
                     lib.seconds_reading, lib.seconds_pruning, lib.seconds_rendering, lib.seconds_neighbours, lib.threads_used);
    }
    return 0;
}
