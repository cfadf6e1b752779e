// silo-track: track the 3-D pose of one person through a sequence of
// silhouette masks by library lookup, Viterbi chaining and spline smoothing
// (paper §2.2-2.4).
//
//   silo-track MASK_FOLDER -l LIB.silo -o OUTDIR [--masks] [options]
//
// OUTDIR gets poses.csv (frame + the 38 parameters, camera-relative),
// points20.json (the 20 points of interest per frame in the input's pixels,
// the layout of silo-render's truth.json), report.json (per-frame energy
// terms, silhouette agreement (IoU), candidates, timings per stage, frames per
// second), track.glb (animated, skinned figure) and track.bvh, overlays/ (the
// fitted silhouette and skeleton over every input frame), overlays.png (a
// contact sheet) and energy.svg (per-frame energy).  Every file is
// written to a temporary name and renamed, so a failed run leaves nothing
// half-written.
#include "common/cli.hpp"
#include "chain_studies.hpp"
#include "refine_track.hpp"

#include "silo/body/body_dimensions.hpp"
#include "silo/body/body_model.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/io/image_io.hpp"
#include "silo/io/overlay.hpp"
#include "silo/io/points_json.hpp"
#include "silo/io/svg_plot.hpp"
#include "silo/io/track_export.hpp"
#include "silo/io/silo_file_writer.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/track/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr const char* tool = "silo-track";
using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

void print_help() {
    std::printf(
        "silo-track - 3-D pose from a sequence of silhouette masks by library lookup (paper §2.2-2.4)\n\n"
        "Usage:\n  silo-track MASK_FOLDER -l LIB.silo -o OUTDIR [options]\n\n"
        "MASK_FOLDER holds one image per frame (PNG, PGM, ...; sorted by name), nonzero = person.\n\n"
        "Options:\n"
        "  -l, --library LIB   the silhouette library (silo-pack; required)\n"
        "  -o, --output DIR    output folder (created; poses.csv, points20.json, report.json)\n"
        "  --masks             the input is a folder of masks (the default and, for now, the only input)\n"
        "  --hits K            library hits per frame (default 50)\n"
        "  --lambda L          weight of the motion term against the silhouette term (default 1)\n"
        "  --no-jumps          do not add kinetic jumps (left-right mirrored candidates)\n"
        "  --second-order      chain with the change of velocity too (Delta(2), pairs of candidates as states;\n"
        "                      resolves legs crossing in side views; about K times slower, so --hits 30 suits it)\n"
        "  --lambda2 L         weight of the velocity-change term (default 1)\n"
        "  --restricted        search only near the last frame's hits (the library's neighbour table, paper Fig. 5),\n"
        "                      with a whole-library scan every --full-every frames and when the match turns poor\n"
        "  --full-every N      with --restricted: whole-library scan every N frames (default 10, 0 = only to recover)\n"
        "  --no-smooth         write the chained poses without spline smoothing\n"
        "  --refine            refine the smoothed track against the masks (paper §2.4, Eq. 6): Nelder-Mead\n"
        "                      over each spline block's offsets and rates of the side-visible joints; slow\n"
        "  --refine-evals N    energy evaluations per block (default 300)\n"
        "  --block N           spline block length in frames (default 11)\n"
        "  --overlap N         spline block overlap in frames (default 5)\n"
        "  --frames N          track only the first N frames\n"
        "  --fps F             frame rate of the input, for the glTF and BVH timing (default 30)\n"
        "  --gltf              also write track.gltf + track.bin (text glTF) beside track.glb\n"
        "  --no-overlays       do not write overlays/ and overlays.png (faster on long clips)\n"
        "  --oracle TRUTH      research: instead of the chain, pick in every frame the candidate closest to\n"
        "                      the truth (points20 layout, e.g. silo-render's truth.json): the retrieval's upper bound\n"
        "  --study-convergence N  research (paper Fig. 13): decode the first-order chain N times, the first\n"
        "                      frame forced to a random library pose; writes convergence.json\n"
        "  --study-prefixes    research (paper Fig. 14): decode every prefix of the clip alone; writes prefixes.json\n"
        "  --seed S            random seed of --study-convergence (default 1)\n"
        "  --quiet             no progress bar or summary\n\n"
        "Example:\n"
        "  silo-render data/eval/mocap/asf-amc/16/16_15.amc -o out/walk --frames 100\n"
        "  silo-track out/walk -l out/quickstart/default.silo -o out/walk-track\n"
        "  silo-eval out/walk-track/points20.json out/walk/truth.json\n");
}

struct frame_log {
    silo::tracker_frame_report report;
    double seconds = 0;     // push() time
    double zeta = 0;        // chosen candidate's silhouette mismatch (pixels)
    double motion = 0;      // Delta to the previous chosen frame (pixels), 0 for the first
    std::int32_t state = -1;
};

} // namespace

int main(int argc, char** argv) {
    std::string input, lib_path, out_dir;
    silo::tracker_options topt;
    silo::spline_options sopt;
    bool quiet = false, smooth = true;
    long max_frames = -1;
    std::string oracle_path;
    double fps = 30;
    bool gltf_text = false, overlays = true, refine = false;
    silo::refine_options ropt;
    long study_runs = 0, study_seed = 1;
    bool study_prefixes = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto need = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
        auto num = [&](double& d, double lo, double hi) {
            const char* v = need();
            if (!v) return false;
            char* e = nullptr;
            d = std::strtod(v, &e);
            return e && !*e && d >= lo && d <= hi;
        };
        double x = 0;
        if (a == "-h" || a == "--help") {
            print_help();
            return 0;
        } else if (a == "-l" || a == "--library") {
            const char* v = need();
            if (!v) return silo::cli::usage_error(tool, "-l needs LIB.silo");
            lib_path = v;
        } else if (a == "-o" || a == "--output") {
            const char* v = need();
            if (!v) return silo::cli::usage_error(tool, "-o needs DIR");
            out_dir = v;
        } else if (a == "--masks") {
        } else if (a == "--hits") {
            if (!num(x, 1, 64) || x != std::floor(x)) return silo::cli::usage_error(tool, "--hits needs 1..64");
            topt.lookup.hits = topt.lookup.min_hits = std::size_t(x);
        } else if (a == "--lambda") {
            if (!num(x, 0, 1e6)) return silo::cli::usage_error(tool, "--lambda needs a number >= 0");
            topt.lambda = float(x);
        } else if (a == "--second-order") {
            topt.second_order = true;
        } else if (a == "--lambda2") {
            if (!num(x, 0, 1e6)) return silo::cli::usage_error(tool, "--lambda2 needs a number >= 0");
            topt.lambda2 = float(x);
        } else if (a == "--no-jumps") {
            topt.kinetic_jumps = false;
        } else if (a == "--restricted") {
            topt.restricted.enabled = true;
        } else if (a == "--full-every") {
            if (!num(x, 0, 1e6) || x != std::floor(x)) return silo::cli::usage_error(tool, "--full-every needs N >= 0 frames");
            topt.restricted.full_scan_every = std::uint32_t(x);
        } else if (a == "--no-smooth") {
            smooth = false;
        } else if (a == "--study-convergence") {
            if (!num(x, 1, 1e6) || x != std::floor(x)) return silo::cli::usage_error(tool, "--study-convergence needs 1..1000000 runs");
            study_runs = long(x);
        } else if (a == "--study-prefixes") {
            study_prefixes = true;
        } else if (a == "--seed") {
            if (!num(x, 0, 1e15) || x != std::floor(x)) return silo::cli::usage_error(tool, "--seed needs an integer >= 0");
            study_seed = long(x);
        } else if (a == "--refine") {
            refine = true;
        } else if (a == "--refine-evals") {
            if (!num(x, 10, 1e6) || x != std::floor(x)) return silo::cli::usage_error(tool, "--refine-evals needs 10..1000000");
            ropt.search.max_evaluations = std::size_t(x);
        } else if (a == "--block") {
            if (!num(x, 3, 1000) || x != std::floor(x)) return silo::cli::usage_error(tool, "--block needs 3..1000 frames");
            sopt.block_length = std::size_t(x);
        } else if (a == "--overlap") {
            if (!num(x, 0, 999) || x != std::floor(x)) return silo::cli::usage_error(tool, "--overlap needs 0..999 frames");
            sopt.overlap = std::size_t(x);
        } else if (a == "--frames") {
            if (!num(x, 1, 1e8) || x != std::floor(x)) return silo::cli::usage_error(tool, "--frames needs N >= 1");
            max_frames = long(x);
        } else if (a == "--fps") {
            if (!num(fps, 0.1, 10000)) return silo::cli::usage_error(tool, "--fps needs frames per second (0.1..10000)");
        } else if (a == "--gltf") {
            gltf_text = true;
        } else if (a == "--no-overlays") {
            overlays = false;
        } else if (a == "--oracle") {
            const char* v = need();
            if (!v) return silo::cli::usage_error(tool, "--oracle needs TRUTH.json");
            oracle_path = v;
        } else if (a == "--quiet") {
            quiet = true;
        } else if (!a.empty() && a[0] == '-') {
            return silo::cli::usage_error(tool, "unknown option " + a);
        } else {
            if (!input.empty()) return silo::cli::usage_error(tool, "more than one input");
            input = a;
        }
    }
    if (input.empty()) return silo::cli::usage_error(tool, "missing MASK_FOLDER input");
    if (lib_path.empty()) return silo::cli::usage_error(tool, "missing -l LIB.silo (build one with silo-pack)");
    if (out_dir.empty()) return silo::cli::usage_error(tool, "missing -o OUTDIR");
    if (sopt.overlap >= sopt.block_length) return silo::cli::usage_error(tool, "--overlap must be smaller than --block");
    if (refine && !smooth) return silo::cli::usage_error(tool, "--refine works on the smoothed track: drop --no-smooth");
    const auto t_start = clock_type::now();

    // Library, mapped in place.
    silo::io::mapped_file mf;
    std::string err;
    if (!mf.open(lib_path, err)) return silo::cli::fail(tool, err);
    silo::silo_file_view file;
    if (const silo::silo_file_error e = silo::silo_file_view::open(mf.data(), mf.size(), file))
        return silo::cli::fail(tool, silo::io::describe(e, lib_path));
    silo::pose_library_view lib;
    if (const silo::library_error e = silo::pose_library_view::open(file, lib))
        return silo::cli::fail(tool, silo::io::describe(e, lib_path));

    // Frames: the images of the folder, by name.
    std::error_code ec;
    if (!std::filesystem::is_directory(input, ec))
        return silo::cli::fail(tool, input + ": not a folder of masks", "video input comes with the segmentation stage; "
                                                                       "for now pass a folder (silo-segment writes one)");
    std::vector<std::filesystem::path> names;
    for (const auto& e : std::filesystem::directory_iterator(input, ec))
        if (e.is_regular_file() && silo::io::is_image_file_name(e.path().string())) names.push_back(e.path());
    std::sort(names.begin(), names.end());
    if (max_frames > 0 && names.size() > std::size_t(max_frames)) names.resize(std::size_t(max_frames));
    if (names.empty()) return silo::cli::fail(tool, input + ": no mask images (.png, .pgm, ...) in the folder");

    silo::io::image8 img;
    silo::io::image_read_options ro;
    ro.channels = 1;
    if (const auto r = silo::io::read_image(names[0].string(), img, ro); !r) return silo::cli::fail(tool, r.description());
    const int width = img.width, height = img.height;
    const std::size_t n = names.size();
    const silo::body_dimensions dims = silo::standard_body_dimensions();

    using tracker_t = silo::tracker<128>;
    const std::size_t bytes = tracker_t::storage_bytes(width, height, lib.views().size(), n, topt);
    std::unique_ptr<std::byte[]> storage(new std::byte[bytes]);
    auto trk = std::make_unique<tracker_t>();
    if (const auto s = trk->init(lib, dims, width, height, n, {storage.get(), bytes}, topt); s != silo::tracker_status::ok)
        return silo::cli::fail(tool, std::string("cannot start the tracker: ") + silo::to_string(s));
    if (topt.restricted.enabled && lib.neighbours().empty() && !quiet)
        std::fprintf(stderr, "%s: warning: %s has no neighbour table (silo-pack --neighbours): --restricted searches only "
                             "the last frame's poses\n", tool, lib_path.c_str());

    std::vector<frame_log> log(n);
    std::vector<std::uint8_t> mask(std::size_t(width) * height);
    double t_read = 0, t_track = 0;
    silo::cli::progress bar("tracking", n, quiet);
    std::size_t skipped = 0;
    for (std::size_t f = 0; f < n; ++f) {
        auto t0 = clock_type::now();
        if (f > 0)
            if (const auto r = silo::io::read_image(names[f].string(), img, ro); !r) return silo::cli::fail(tool, r.description());
        if (img.width != width || img.height != height)
            return silo::cli::fail(tool, names[f].string() + ": " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                                             " differs from the first mask's " + std::to_string(width) + "x" +
                                             std::to_string(height));
        for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = img.pixels[i] > 127 ? 255 : 0;
        t_read += seconds_since(t0);
        t0 = clock_type::now();
        log[f].report = trk->push({mask.data(), width, height});
        log[f].seconds = seconds_since(t0);
        t_track += log[f].seconds;
        if (log[f].report.status == silo::tracker_status::skipped) ++skipped;
        else if (log[f].report.status != silo::tracker_status::ok)
            return silo::cli::fail(tool, names[f].string() + ": " + silo::to_string(log[f].report.status));
        bar.update(f + 1);
    }
    bar.finish();
    if (skipped == n) return silo::cli::fail(tool, input + ": no frame has a usable silhouette (all masks empty or tiny)");

    // Chain, then poses.
    auto t0 = clock_type::now();
    std::vector<std::int32_t> path(n);
    if (trk->decode(path) != n) return silo::cli::fail(tool, "internal error: decoding the chain failed");
    if (!oracle_path.empty()) {
        silo::io::points_file truth;
        if (const auto r = silo::io::read_points_json(oracle_path, truth); !r) return silo::cli::fail(tool, r.description());
        for (std::size_t f = 0; f < n; ++f) {
            const auto it = truth.frames.find(long(f));
            if (path[f] == silo::viterbi_skipped || it == truth.frames.end() || it->second.size() != silo::point_count) continue;
            double best = 1e300;
            for (std::uint32_t c = 0; c < log[f].report.candidates; ++c) {
                const silo::pose_vector q = trk->pose(f, std::int32_t(c));
                silo::body_pose_frames fk;
                silo::forward_kinematics(dims, q, fk);
                const double s = q[silo::index(silo::pose_parameter::image_scale)];
                double e = 0;
                for (std::size_t k = 0; k < silo::point_count; ++k) {
                    const double dx = q[silo::index(silo::pose_parameter::image_tx)] + s * fk.points[k].x() - it->second[k][0];
                    const double dy = q[silo::index(silo::pose_parameter::image_ty)] - s * fk.points[k].y() - it->second[k][1];
                    e += dx * dx + dy * dy;
                }
                if (e < best) {
                    best = e;
                    path[f] = std::int32_t(c);
                }
            }
        }
    }
    std::string study_convergence_json, study_prefixes_json;
    if (study_runs > 0 || study_prefixes) {
        silo::cli::chain_tables tables;
        tables.lambda = topt.lambda;
        tables.jump_pairs = topt.kinetic_jumps;
        tables.weights = silo::standard_motion_weights(dims.stature);
        tables.unary.resize(n);
        tables.states.resize(n);
        tables.boxes.resize(n);
        for (std::size_t f = 0; f < n; ++f) {
            tables.boxes[f] = log[f].report.frame;
            if (log[f].report.status != silo::tracker_status::ok) continue;
            for (std::uint32_t c = 0; c < log[f].report.candidates; ++c) {
                tables.unary[f].push_back(trk->candidate(f, std::int32_t(c)).zeta);
                silo::part_motion_state st;
                silo::compute_motion_state(dims, trk->pose(f, std::int32_t(c)), st, tables.weights);
                tables.states[f].push_back(st);
            }
        }
        silo::cli::compute_transitions(tables);
        auto list = [](const auto& v) {
            std::string r = "[";
            for (std::size_t i = 0; i < v.size(); ++i) {
                if (i) r += ", ";
                silo::cli::append_double(r, double(v[i]), 6);
            }
            return r + "]";
        };
        if (study_runs > 0) {
            const auto c = silo::cli::study_convergence(tables, lib, dims, std::size_t(study_runs), std::uint64_t(study_seed));
            study_convergence_json = "{\"study\": \"convergence (paper Fig. 13)\", \"chain\": \"first order\", \"runs\": " +
                                     std::to_string(c.runs) + ", \"seed\": " + std::to_string(study_seed) +
                                     ",\n \"distinct_per_frame\": " + list(c.distinct) +
                                     ",\n \"distinct_solutions_per_frame\": " + list(c.distinct_paths) +
                                     ",\n \"agree_with_free_chain_per_frame\": " + list(c.agree) + "}\n";
        }
        if (study_prefixes) {
            const auto p = silo::cli::study_prefixes(tables);
            study_prefixes_json = "{\"study\": \"end effects (paper Fig. 14)\", \"chain\": \"first order\",\n \"length\": " +
                                  list(p.length) + ",\n \"changed_frames\": " + list(p.changed) +
                                  ",\n \"reach\": " + list(p.reach) + "}\n";
        }
    }
    const std::size_t d = silo::pose_parameter_count;
    std::vector<double> raw(n * d, 0.0), smoothed(n * d, 0.0);
    silo::motion_weights mw = silo::standard_motion_weights(dims.stature);
    silo::part_motion_state prev_state{}, state{};
    bool have_prev = false;
    for (std::size_t f = 0; f < n; ++f) {
        log[f].state = path[f];
        if (path[f] == silo::viterbi_skipped) continue;
        const silo::pose_vector q = trk->pose(f, path[f]);
        for (std::size_t j = 0; j < d; ++j) raw[f * d + j] = q[int(j)];
        log[f].zeta = trk->candidate(f, path[f]).zeta;
        silo::compute_motion_state(dims, q, state);
        log[f].motion = have_prev ? silo::motion_difference(prev_state, state, mw) : 0.0;
        prev_state = state;
        have_prev = true;
    }
    silo::fill_skipped_poses(path, raw);
    const double t_chain = seconds_since(t0);
    t0 = clock_type::now();
    if (smooth) {
        std::vector<double> coeffs(silo::spline_coefficient_count(n, d, sopt));
        if (silo::smooth_poses(raw, n, coeffs, smoothed, sopt) != silo::spline_status::ok)
            return silo::cli::fail(tool, "internal error: smoothing failed");
    } else {
        smoothed = raw;
    }
    const double t_smooth = seconds_since(t0);
    t0 = clock_type::now();
    silo::cli::refine_track_report refine_rep;
    if (refine) {
        std::vector<std::uint8_t> rmask(std::size_t(width) * height);
        std::string rerr;
        bool read_failed = false;
        silo::cli::progress bar3("refining", n, quiet);
        auto mask_of = [&](std::size_t f) -> silo::mask_view {
            bar3.update(f + 1);
            if (path[f] == silo::viterbi_skipped) return {};
            if (const auto r = silo::io::read_image(names[f].string(), img, ro); !r || img.width != width || img.height != height) {
                read_failed = true;
                rerr = r ? names[f].string() + ": size changed" : r.description();
                return {};
            }
            for (std::size_t i = 0; i < rmask.size(); ++i) rmask[i] = img.pixels[i] > 127 ? 255 : 0;
            return {rmask.data(), width, height};
        };
        smoothed = raw;
        if (!silo::cli::refine_track(dims, smoothed, n, width, height, mask_of, ropt, sopt, refine_rep))
            return silo::cli::fail(tool, "internal error: refinement failed");
        bar3.finish();
        if (read_failed) return silo::cli::fail(tool, rerr);
    }
    const double t_refine = seconds_since(t0);
    std::vector<silo::pose_vector> final_poses(n);
    for (std::size_t f = 0; f < n; ++f)
        for (std::size_t j = 0; j < d; ++j) final_poses[f][int(j)] = smoothed[f * d + j];

    // Agreement of the fitted silhouette with the observed one (IoU), and the overlays.
    t0 = clock_type::now();
    std::filesystem::create_directories(out_dir, ec);
    if (ec) return silo::cli::fail(tool, "cannot create " + out_dir + ": " + ec.message());
    const auto out = std::filesystem::path(out_dir);
    std::vector<double> iou(n, 0.0);
    std::vector<silo::io::image8> sheet;
    const std::size_t sheet_count = std::min<std::size_t>(n, 16);
    if (overlays) std::filesystem::create_directories(out / "overlays", ec);
    if (ec) return silo::cli::fail(tool, "cannot create " + (out / "overlays").string() + ": " + ec.message());
    std::vector<std::uint8_t> fitted;
    silo::cli::progress bar2("overlays", n, quiet || !overlays);
    for (std::size_t f = 0; f < n; ++f) {
        if (const auto r = silo::io::read_image(names[f].string(), img, ro); !r) return silo::cli::fail(tool, r.description());
        silo::io::pose_silhouette_mask(dims, final_poses[f], width, height, fitted);
        std::size_t inter = 0, uni = 0;
        for (std::size_t i = 0; i < fitted.size(); ++i) {
            const bool a = img.pixels[i] > 127, b = fitted[i] != 0;
            inter += a && b;
            uni += a || b;
        }
        iou[f] = uni ? double(inter) / double(uni) : 0.0;
        if (!overlays) continue;
        silo::io::image8 ov;
        if (!silo::io::render_pose_overlay(img, dims, final_poses[f], ov, err)) return silo::cli::fail(tool, err);
        char name[64];
        std::snprintf(name, sizeof name, "overlay_%05zu.png", f);
        if (!silo::io::write_png_file((out / "overlays" / name).string(), ov, err)) return silo::cli::fail(tool, err);
        if (sheet_count && (f * sheet_count) / n != ((f + 1) * sheet_count) / n) sheet.push_back(std::move(ov));
        bar2.update(f + 1);
    }
    bar2.finish();
    if (overlays && !sheet.empty()) {
        silo::io::image8 contact;
        if (!silo::io::make_contact_sheet(sheet, contact, err) ||
            !silo::io::write_png_file((out / "overlays.png").string(), contact, err))
            return silo::cli::fail(tool, err);
    }
    const double t_overlay = seconds_since(t0);

    // Exports: glTF (binary, and text on request) and BVH of the body model.
    t0 = clock_type::now();
    silo::io::track_motion motion;
    motion.dimensions = dims;
    motion.poses = final_poses;
    motion.fps = fps;
    silo::io::track_gltf_options go;
    if (!silo::io::write_track_gltf(motion, (out / "track.glb").string(), go, err)) return silo::cli::fail(tool, err);
    if (gltf_text) {
        go.container = silo::io::gltf_container::gltf_with_bin;
        if (!silo::io::write_track_gltf(motion, (out / "track.gltf").string(), go, err)) return silo::cli::fail(tool, err);
    }
    if (!silo::io::write_track_bvh(motion, (out / "track.bvh").string(), {}, err)) return silo::cli::fail(tool, err);
    {
        std::vector<silo::io::plot_series> series(3);
        series[0].name = "zeta (silhouette mismatch, px)";
        series[1].name = "lambda x Delta (motion, px)";
        series[2].name = "1 - IoU (x 10)";
        for (std::size_t f = 0; f < n; ++f) {
            const bool real = path[f] != silo::viterbi_skipped;
            series[0].values.push_back(real ? log[f].zeta : std::nan(""));
            series[1].values.push_back(real ? topt.lambda * log[f].motion : std::nan(""));
            series[2].values.push_back(10.0 * (1.0 - iou[f]));
        }
        silo::io::plot_options po;
        po.title = "per-frame energy: " + std::filesystem::path(input).filename().string();
        if (!silo::io::write_plot_svg((out / "energy.svg").string(), series, err, po)) return silo::cli::fail(tool, err);
    }
    const double t_export = seconds_since(t0);

    // Outputs.
    std::string csv = "frame";
    for (const auto name : silo::pose_parameter_names) {
        csv += ',';
        csv += name;
    }
    csv += '\n';
    std::string pts = "{\"names\": [";
    for (std::size_t k = 0; k < silo::point_count; ++k) {
        if (k) pts += ", ";
        silo::cli::append_json_string(pts, silo::point_names[k]);
    }
    pts += "], \"units\": \"px\", \"source\": ";
    silo::cli::append_json_string(pts, std::filesystem::path(input).filename().string());
    pts += ", \"library\": ";
    silo::cli::append_json_string(pts, std::filesystem::path(lib_path).filename().string());
    pts += ",\n \"frames\": [\n";
    for (std::size_t f = 0; f < n; ++f) {
        silo::pose_vector q;
        for (std::size_t j = 0; j < d; ++j) q[int(j)] = smoothed[f * d + j];
        csv += std::to_string(f);
        for (std::size_t j = 0; j < d; ++j) {
            char buf[32];
            std::snprintf(buf, sizeof buf, ",%.9g", q[int(j)]);
            csv += buf;
        }
        csv += '\n';
        silo::body_pose_frames fk;
        silo::forward_kinematics(dims, q, fk);
        const double s = q[silo::index(silo::pose_parameter::image_scale)];
        const double tx = q[silo::index(silo::pose_parameter::image_tx)], ty = q[silo::index(silo::pose_parameter::image_ty)];
        pts += f ? ",\n  {\"index\": " : "  {\"index\": ";
        pts += std::to_string(f) + ", \"file\": ";
        silo::cli::append_json_string(pts, names[f].filename().string());
        pts += std::string(", \"tracked\": ") + (path[f] == silo::viterbi_skipped ? "false" : "true") + ", \"points\": [";
        for (std::size_t k = 0; k < silo::point_count; ++k) {
            const Eigen::Vector3d& p = fk.points[k];
            pts += k ? ", [" : "[";
            silo::cli::append_double(pts, tx + s * p.x(), 7);
            pts += ", ";
            silo::cli::append_double(pts, ty - s * p.y(), 7);
            pts += ", ";
            silo::cli::append_double(pts, -s * p.z(), 7);
            pts += "]";
        }
        pts += "]}";
    }
    pts += "\n ]}\n";
    const double t_total_track = t_track;
    std::string rep = "{\"input\": ";
    silo::cli::append_json_string(rep, input);
    rep += ", \"library\": ";
    silo::cli::append_json_string(rep, lib_path);
    rep += ", \"library_views\": " + std::to_string(lib.views().size());
    rep += ", \"frames\": " + std::to_string(n) + ", \"skipped_frames\": " + std::to_string(skipped);
    rep += ", \"width\": " + std::to_string(width) + ", \"height\": " + std::to_string(height);
    rep += ",\n \"settings\": {\"hits\": " + std::to_string(topt.lookup.hits) +
           ", \"kinetic_jumps\": " + (topt.kinetic_jumps ? "true" : "false") + ", \"lambda\": ";
    silo::cli::append_double(rep, topt.lambda, 6);
    rep += std::string(", \"second_order\": ") + (topt.second_order ? "true" : "false") + ", \"lambda2\": ";
    silo::cli::append_double(rep, topt.lambda2, 6);
    rep += std::string(", \"smooth\": ") + (smooth ? "true" : "false") + ", \"block\": " + std::to_string(sopt.block_length) +
           ", \"overlap\": " + std::to_string(sopt.overlap) + ", \"oracle\": " + (oracle_path.empty() ? "false" : "true") +
           ", \"refine\": " + (refine ? "true" : "false") + ", \"refine_evaluations\": " +
           std::to_string(ropt.search.max_evaluations) +
           ", \"restricted\": " + (topt.restricted.enabled ? "true" : "false") +
           ", \"full_scan_every\": " + std::to_string(topt.restricted.full_scan_every) +
           ", \"library_neighbours\": " + std::to_string(lib.neighbours().max_neighbours()) + "}";
    if (refine) {
        rep += ",\n \"refinement\": {\"blocks\": " + std::to_string(refine_rep.blocks) +
               ", \"evaluations\": " + std::to_string(refine_rep.evaluations) + ", \"mean_zeta_before\": ";
        silo::cli::append_double(rep, refine_rep.before, 6);
        rep += ", \"mean_zeta_after\": ";
        silo::cli::append_double(rep, refine_rep.after, 6);
        rep += "}";
    }
    rep += ",\n \"seconds\": {\"read\": ";
    silo::cli::append_double(rep, t_read, 6);
    rep += ", \"track\": ";
    silo::cli::append_double(rep, t_total_track, 6);
    rep += ", \"decode\": ";
    silo::cli::append_double(rep, t_chain, 6);
    rep += ", \"smooth\": ";
    silo::cli::append_double(rep, t_smooth, 6);
    rep += ", \"overlays_and_iou\": ";
    silo::cli::append_double(rep, t_overlay, 6);
    rep += ", \"export\": ";
    silo::cli::append_double(rep, t_export, 6);
    rep += ", \"refine\": ";
    silo::cli::append_double(rep, t_refine, 6);
    const double core = t_total_track + t_chain + t_smooth + t_refine;
    rep += "}, \"tracking_fps\": ";
    silo::cli::append_double(rep, core > 0 ? double(n) / core : 0.0, 6);
    rep += ", \"tracker_storage_bytes\": " + std::to_string(bytes);
    double sum_zeta = 0, sum_motion = 0;
    for (const auto& l : log) {
        sum_zeta += l.zeta;
        sum_motion += l.motion;
    }
    rep += ",\n \"energy\": {\"zeta\": ";
    silo::cli::append_double(rep, sum_zeta, 8);
    rep += ", \"motion\": ";
    silo::cli::append_double(rep, sum_motion, 8);
    rep += ", \"total\": ";
    silo::cli::append_double(rep, sum_zeta + topt.lambda * sum_motion, 8);
    double mean_iou = 0;
    for (double v : iou) mean_iou += v / double(n);
    rep += "}, \"mean_iou\": ";
    silo::cli::append_double(rep, mean_iou, 6);
    double examined = 0;
    for (const auto& l : log) examined += double(l.report.examined);
    rep += ", \"mean_examined_fraction\": ";
    silo::cli::append_double(rep, n && !lib.views().empty() ? examined / double(n) / double(lib.views().size()) : 0.0, 6);
    rep += ",\n \"per_frame\": [\n";
    for (std::size_t f = 0; f < n; ++f) {
        const auto& l = log[f];
        rep += f ? ",\n  {\"index\": " : "  {\"index\": ";
        rep += std::to_string(f) + ", \"status\": \"" + (l.report.status == silo::tracker_status::ok ? "ok" : "skipped") + "\"";
        rep += ", \"hits\": " + std::to_string(l.report.hits) + ", \"candidates\": " + std::to_string(l.report.candidates);
        rep += ", \"examined\": " + std::to_string(l.report.examined) +
               ", \"full_scan\": " + (l.report.full_scan ? "true" : "false");
        rep += ", \"chosen\": " + std::to_string(l.state) + ", \"zeta\": ";
        silo::cli::append_double(rep, l.zeta, 6);
        rep += ", \"best_zeta\": ";
        silo::cli::append_double(rep, l.report.best_zeta, 6);
        rep += ", \"motion\": ";
        silo::cli::append_double(rep, l.motion, 6);
        rep += ", \"iou\": ";
        silo::cli::append_double(rep, iou[f], 6);
        rep += ", \"box\": [";
        silo::cli::append_double(rep, l.report.frame.centre_x, 6);
        rep += ", ";
        silo::cli::append_double(rep, l.report.frame.centre_y, 6);
        rep += ", ";
        silo::cli::append_double(rep, l.report.frame.height, 6);
        rep += "], \"ms\": ";
        silo::cli::append_double(rep, l.seconds * 1e3, 5);
        rep += "}";
    }
    rep += "\n ]}\n";
    if (!silo::cli::write_file_atomic((out / "poses.csv").string(), csv, err) ||
        !silo::cli::write_file_atomic((out / "points20.json").string(), pts, err) ||
        !silo::cli::write_file_atomic((out / "report.json").string(), rep, err))
        return silo::cli::fail(tool, err);
    if (!study_convergence_json.empty() &&
        !silo::cli::write_file_atomic((out / "convergence.json").string(), study_convergence_json, err))
        return silo::cli::fail(tool, err);
    if (!study_prefixes_json.empty() && !silo::cli::write_file_atomic((out / "prefixes.json").string(), study_prefixes_json, err))
        return silo::cli::fail(tool, err);
    if (!quiet)
        std::fprintf(stderr,
                     "%s: %zu frames (%zu skipped) at %.1f frames/s (tracking only), %.2f s in all, mean IoU %.3f\n"
                     "%s: wrote %s/ poses.csv points20.json report.json track.glb track.bvh energy.svg%s\n"
                     "%s: view track.glb in any glTF viewer (e.g. Blender: File > Import > glTF 2.0)\n",
                     tool, n, skipped, core > 0 ? double(n) / core : 0.0, seconds_since(t_start), mean_iou, tool,
                     out_dir.c_str(), overlays ? " overlays.png overlays/" : "", tool);
    return 0;
}
