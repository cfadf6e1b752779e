// silo-track: the 3-D pose of one person through a video, a folder of frames or of silhouette
// masks, by library lookup, Viterbi chaining and spline smoothing (paper §2.1-2.4).
//   silo-track VIDEO|FRAME_FOLDER|MASK_FOLDER -l LIB.silo -o OUTDIR [options]
// The work is the pipeline layer's (pipeline/include/silo/pipeline/): clip_input gives the masks,
// clip_tracker tracks them (batch, or online: each pose printed as soon as it is final),
// clip_outputs writes poses.csv, points20.json, report.json, track.glb, track.bvh, trajectory.csv,
// overlays and energy.svg, each atomically.  This file parses the options (CLI11) and calls them.
#include "common/cli_options.hpp"
#include "common/segmentation_options.hpp"
#include "common/segmentation_pipeline.hpp"
#include "silo-track/help.hpp"
#include "tracker_feedback.hpp"

#include "silo/io/body_json.hpp"
#include "silo/io/image_io.hpp"
#include "silo/io/points_json.hpp"
#include "silo/pipeline/clip_input.hpp"
#include "silo/pipeline/clip_outputs.hpp"
#include "silo/pipeline/clip_tracker.hpp"
#include "silo/pipeline/library_file.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace {
constexpr const char* tool = "silo-track";
using clock_type = std::chrono::steady_clock;
using silo::pipeline::input_kind;
double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }
// Frames pushed in batch mode when the length of a stream is not known beforehand.
constexpr std::size_t max_stream_frames = 20000, max_stream_frames_second_order = 2000;
} // namespace

int main(int argc, char** argv) {
    namespace sc = silo::cli;
    silo::pipeline::clip_options copt; // one struct a stage, silo-track's defaults (clip_tracker.hpp)
    silo::pipeline::fit_track_options& fopt = copt.body.fit;
    silo::tracker_options& topt = copt.chain.tracker;
    silo::pipeline::world_stage_options wopt;
    sc::segmentation_options seg_opt;
    std::string lib_path, out_dir, online_out, oracle_path, body_path;
    bool quiet = false, save_masks = false, save_fitted = false, overlay_on_mask = false, gltf_text = false;
    bool overlays = true, feedback = false, summary = false;
    double fps = 0;
    std::optional<input_kind> forced_kind;
    sc::tool_app app;
    // An option of two words: `set` gets whether it was the first.
    auto choice = [&app](const char* name, const char* a, const char* b, const std::string& msg, std::function<void(bool)> set) {
        sc::add_value(app, name, [=](const std::string& v) { v == a || v == b ? set(v == a) : throw sc::usage_failure(msg); }, msg);
    };
    sc::add_segmentation_options(app, seg_opt);
    sc::add_string(app, "-l,--library", lib_path, "-l needs LIB.silo");
    sc::add_string(app, "-o,--output", out_dir, "-o needs DIR");
    sc::add_flag(app, "--masks", [&] { forced_kind = input_kind::masks; });
    sc::add_flag(app, "--segment", [&] { forced_kind = input_kind::frames; });
    sc::add_number(app, "--hits", 1, 64, "--hits needs 1..64", [&](double x) { copt.chain.hits = std::size_t(x); }, true);
    sc::add_number(app, "--lambda", topt.lambda, 0, 1e6, "--lambda needs a number >= 0");
    sc::add_flag(app, "--second-order", [&] { copt.chain.second_order = true; });
    sc::add_flag(app, "--first-order", [&] { copt.chain.second_order = false; });
    sc::add_number(app, "--lambda2", topt.lambda2, 0, 1e6, "--lambda2 needs a number >= 0");
    sc::add_number(app, "--label-lag", copt.labels.lag, 0, double(silo::limb_labeller::max_lag),
                   "--label-lag needs 0.." + std::to_string(silo::limb_labeller::max_lag) + " frames");
    sc::add_flag(app, "--no-relabel", copt.labels.relabel, false);
    sc::add_flag(app, "--no-stride-labels", copt.labels.limbs.strides, false);
    sc::add_flag(app, "--no-jumps", topt.kinetic_jumps, false);
    choice("--lookup-memory", "per-view", "bounded", "--lookup-memory needs per-view or bounded",
           [&](bool per_view) { copt.chain.per_view_lookup = per_view; });
    sc::add_flag(app, "--restricted", topt.restricted.enabled);
    sc::add_number(app, "--full-every", topt.restricted.full_scan_every, 0, 1e6, "--full-every needs N >= 0 frames");
    sc::add_flag(app, "--no-smooth", copt.smooth.enabled, false);
    sc::add_number(app, "--study-convergence", copt.studies.convergence_runs, 1, 1e6, "--study-convergence needs 1..1000000 runs");
    sc::add_flag(app, "--study-prefixes", copt.studies.prefixes);
    sc::add_number(app, "--seed", copt.studies.seed, 0, 1e15, "--seed needs an integer >= 0");
    sc::add_string(app, "--body", body_path, "--body needs BODY.json");
    choice("--landmarks", "model", "mocap", "--landmarks needs mocap or model", [&](bool m) { copt.body.model_landmarks = m; });
    sc::add_flag(app, "--no-calibrate", copt.body.calibrate, false);
    sc::add_flag(app, "--no-fit", copt.body.fit_frames, false);
    sc::add_number(app, "--body-hits", copt.body.second_pass_hits, 0, 64, "--body-hits needs 0..64");
    sc::add_number(app, "--body-placed", copt.body.placed_hits, 0, 128, "--body-placed needs 0..128");
    sc::add_number(app, "--calibration-seconds", copt.body.calibration_seconds, 0, 3600, "--calibration-seconds needs seconds >= 0");
    sc::add_number(app, "--online-calibrations", copt.body.online_calibrations, 1, 4, "--online-calibrations needs 1..4");
    sc::add_flag(app, "--no-rechain", copt.body.online_rechain, false);
    sc::add_number(app, "--calibration-frames", fopt.calibration_frames, 1, 16, "--calibration-frames needs 1..16");
    sc::add_number(app, "--fit-depth-sd", 0, 100, "--fit-depth-sd needs pixels >= 0",
                   [&](double x) { fopt.frame_fit.depth_sd_px = fopt.calibration.fit.depth_sd_px = x; });
    sc::add_number(app, "--fit-iterations", fopt.frame_fit.iterations, 1, 100, "--fit-iterations needs 1..100");
    sc::add_flag(app, "--feedback", feedback);
    sc::add_flag(app, "--refine", copt.refine.enabled);
    sc::add_number(app, "--refine-evals", copt.refine.refine.search.max_evaluations, 10, 1e6, "--refine-evals needs 10..1000000");
    sc::add_number(app, "--block", copt.smooth.spline.block_length, 3, 1000, "--block needs 3..1000 frames");
    sc::add_number(app, "--overlap", copt.smooth.spline.overlap, 0, 999, "--overlap needs 0..999 frames");
    sc::add_number(app, "--fps", fps, 0.1, 10000, "--fps needs frames per second (0.1..10000)");
    sc::add_flag(app, "--online", copt.online.enabled);
    sc::add_number(app, "--delay", copt.online.delay_seconds, 0, 3600, "--delay needs seconds (0..3600)");
    sc::add_string(app, "--online-out", online_out, "--online-out needs FILE");
    sc::add_flag(app, "--save-masks", save_masks);
    sc::add_flag(app, "--save-fitted", save_fitted);
    choice("--overlay-on", "mask", "frame", "--overlay-on needs frame or mask", [&](bool m) { overlay_on_mask = m; });
    sc::add_flag(app, "--gltf", gltf_text);
    sc::add_flag(app, "--no-overlays", overlays, false);
    sc::add_string(app, "--oracle", oracle_path, "--oracle needs TRUTH.json");
    sc::add_flag(app, "--quiet", quiet);
    sc::add_flag(app, "--summary", summary);
    sc::add_number(app, "--stature", wopt.placement.stature, 0.5, 2.5, "--stature needs metres (0.5..2.5)");
    sc::add_number(app, "--elevation", -30, 80, "--elevation needs degrees (-30..80)",
                   [&](double x) { wopt.placement.elevation = x * std::numbers::pi / 180.0; });
    sc::add_flag(app, "--no-foot-lock", wopt.lock_feet, false);
    std::vector<std::string> inputs;
    if (const auto rc = sc::parse(app, tool, argc, argv, sc::print_track_help, &inputs)) return *rc;
    const bool online = copt.online.enabled, refine = copt.refine.enabled;
    if (inputs.size() > 1) return sc::usage_error(tool, "more than one input");
    if (inputs.empty()) return sc::usage_error(tool, "missing INPUT (a video, '-', a folder of frames or of masks)");
    const std::string input = inputs.front();
    if (lib_path.empty()) return sc::usage_error(tool, "missing -l LIB.silo (build one with silo-pack)");
    if (out_dir.empty()) return sc::usage_error(tool, "missing -o OUTDIR");
    if (copt.smooth.spline.overlap >= copt.smooth.spline.block_length) return sc::usage_error(tool, "--overlap must be smaller than --block");
    if (online && !oracle_path.empty()) return sc::usage_error(tool, "--oracle needs the whole clip: drop --online");
    if (refine && !copt.smooth.enabled) return sc::usage_error(tool, "--refine works on the smoothed track: drop --no-smooth");
    if (online && refine) return sc::usage_error(tool, "--refine works on the whole clip: drop --online");
    if (online && (copt.studies.convergence_runs > 0 || copt.studies.prefixes))
        return sc::usage_error(tool, "--study-convergence and --study-prefixes need the whole clip: drop --online");
    if (!online && !online_out.empty()) return sc::usage_error(tool, "--online-out needs --online");
    if (int rc = sc::finish_segmentation_options(tool, seg_opt)) return rc;
    const auto t_start = clock_type::now();
    if (!body_path.empty()) {
        silo::body_proportions b;
        if (const auto r = silo::io::read_body_json(body_path, b); !r) return sc::fail(tool, r.description());
        copt.body.start_body = b;
    }
    silo::io::points_file truth;
    if (!oracle_path.empty()) {
        if (const auto r = silo::io::read_points_json(oracle_path, truth); !r) return sc::fail(tool, r.description());
        copt.oracle = &truth;
    }

    // The library, mapped in place; the input's masks (video and frames segmented).
    silo::pipeline::library_file library;
    silo::pipeline::pipeline_error perr;
    if (!library.open(lib_path, perr)) return sc::fail(tool, perr);
    const silo::pose_library_view& lib = library.view();
    silo::pipeline::input_options iopt;
    iopt.segmentation = seg_opt;
    iopt.kind = forced_kind;
    silo::pipeline::clip_input in;
    std::unique_ptr<sc::progress> seg_bar;
    if (!in.open(input, iopt, sc::tool_messages(tool, quiet, seg_bar), perr)) return sc::fail(tool, perr);
    seg_bar.reset();
    const input_kind kind = in.kind();
    const std::string& input_name = in.name();
    const int width = in.width(), height = in.height();
    if (fps <= 0) fps = in.fps() > 0 ? in.fps() : 30;
    std::size_t window = 0; // batch: the clip's length is the tracker's window
    if (!online) {
        std::int64_t known = -1;
        if (!in.frames_to_come(known, perr)) return sc::fail(tool, perr);
        if (known < 0) known = std::int64_t(copt.chain.second_order.value_or(false) ? max_stream_frames_second_order : max_stream_frames);
        if (known == 0) return sc::fail(tool, input_name + ": no frames to track");
        window = std::size_t(known);
    }
    std::error_code ec;
    const std::filesystem::path out(out_dir);
    if (save_masks) std::filesystem::create_directories(out / "masks", ec);
    if (ec) return sc::fail(tool, "cannot create " + (out / "masks").string() + ": " + ec.message());
    // Online: each pose printed as soon as it is final (with the header first: an empty stream prints nothing).
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> online_file(nullptr, &std::fclose);
    if (online && !online_out.empty() && online_out != "-") {
        online_file.reset(std::fopen(online_out.c_str(), "w"));
        if (!online_file) return sc::fail(tool, "cannot write " + online_out + ": " + std::strerror(errno));
    }
    std::FILE* online_stream = online_file ? online_file.get() : stdout;
    std::string line;
    copt.online.on_final_pose = [&, printed = std::size_t{0}](std::size_t f, const silo::pose_vector& q) mutable {
        line = printed++ ? std::string() : silo::pipeline::pose_csv_header();
        silo::pipeline::append_pose_csv_row(line, f, q);
        std::fwrite(line.data(), 1, line.size(), online_stream);
        std::fflush(online_stream);
    };

    silo::pipeline::clip_tracker trk;
    std::string err;
    if (!trk.start(lib, width, height, window, fps, copt, err)) return sc::fail(tool, err);
    if (topt.restricted.enabled && lib.neighbours().empty() && !quiet)
        std::fprintf(stderr, "%s: warning: %s has no neighbour table (silo-pack --neighbours): --restricted searches only "
                             "the last frame's poses\n", tool, lib_path.c_str());
    sc::feedback_state fitted_prior;
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    std::vector<std::uint8_t> mask;
    double t_read = 0;
    const std::int64_t expected = online ? in.source().frame_count() : std::int64_t(window);
    sc::progress bar("tracking", expected > 0 ? std::size_t(expected) : 0, quiet);
    std::size_t skipped = 0, pushed = 0;
    std::string png;
    silo::io::frame& fr = in.frame();
    for (;; ++pushed) {
        auto t0 = clock_type::now();
        bool got = false;
        if (!in.next(mask, got, perr)) return sc::fail(tool, perr);
        if (!got) break;
        if (!online && pushed >= window)
            return sc::fail(tool, input_name + ": more than " + std::to_string(window) + " frames from a stream",
                            "track it with --online, or only the first N frames with --frames N");
        if (save_masks) {
            char name[40];
            std::snprintf(name, sizeof name, "mask_%06lld.png", static_cast<long long>(fr.number));
            if (!silo::io::encode_png(mask.data(), width, height, 1, width, png) ||
                !sc::write_file_atomic((out / "masks" / name).string(), png, err))
                return sc::fail(tool, err.empty() ? "cannot encode the mask of frame " + std::to_string(fr.number) : err);
        }
        t_read += seconds_since(t0);
        silo::tracker_frame_report report;
        if (!trk.push({mask.data(), width, height}, fr.number, fr.name, report, err)) return sc::fail(tool, err);
        if (feedback && kind != input_kind::masks)
            sc::feed_back_silhouette(trk.chain(), pushed, report, dims, width, height, fitted_prior, in.segmentation());
        if (report.status == silo::tracker_status::skipped) ++skipped;
        else if (report.status != silo::tracker_status::ok)
            return sc::fail(tool, input_name + ": frame " + std::to_string(fr.number) + ": " + silo::to_string(report.status));
        bar.update(pushed + 1);
    }
    bar.finish();
    if (pushed == 0)
        return sc::fail(tool, kind == input_kind::masks ? input_name + ": no mask images (.png, .pgm, ...) to track"
                                                        : input_name + ": no frames to track");
    if (skipped == pushed) return sc::fail(tool, input_name + ": no frame has a usable silhouette (all masks empty or tiny)");

    // The rest of the pipeline (chain, body pass, labels, smoothing, refinement), then its outputs.
    silo::pipeline::clip_track track;
    if (!trk.finish(track, err)) return sc::fail(tool, err);
    online_file.reset();
    const std::size_t n = track.size();
    silo::pipeline::report_context ctx = silo::pipeline::report_context_for(in, lib_path, lib);
    // Fitted-vs-observed IoU, and the overlays: over the input's own frames (read again) unless they
    // are masks anyway or cannot be read twice.
    auto t0 = clock_type::now();
    std::filesystem::create_directories(out_dir, ec);
    if (ec) return sc::fail(tool, "cannot create " + out_dir + ": " + ec.message());
    std::unique_ptr<silo::io::frame_source> again;
    if (overlays && kind != input_kind::masks && !overlay_on_mask) {
        if (!in.source().can_rewind()) {
            overlay_on_mask = true;
            if (!quiet) std::fprintf(stderr, "%s: note: %s can be read only once: the overlays are drawn over the masks\n", tool, input_name.c_str());
        } else if (const auto r = silo::io::open_frame_source(input, again, sc::frame_source_options_for(seg_opt)); !r) {
            return sc::fail(tool, r.description());
        } else if (int rc = sc::skip_frames(tool, *again, seg_opt.start)) {
            return rc;
        }
    }
    if (kind == input_kind::masks) overlay_on_mask = true;
    sc::progress bar2("overlays", n, quiet || !overlays);
    silo::pipeline::overlay_options oo;
    oo.dir = out_dir;
    oo.overlays = overlays;
    oo.save_fitted = save_fitted;
    oo.frames = overlay_on_mask ? nullptr : again.get();
    oo.input_name = input_name;
    oo.progress = [&](std::size_t done, std::size_t) { bar2.update(done); };
    silo::pipeline::clip_agreement agreement;
    if (!silo::pipeline::draw_agreement(track, oo, agreement, perr)) return sc::fail(tool, perr);
    bar2.finish();
    ctx.seconds_overlays = seconds_since(t0);
    t0 = clock_type::now(); // world placement: on the floor, in metres, frames first..last tracked, feet locked
    silo::pipeline::world_stage_result world;
    if (!silo::pipeline::place_in_world(track, agreement, wopt, world, err)) return sc::fail(tool, err);
    ctx.seconds_world = seconds_since(t0);
    t0 = clock_type::now(); // glTF (binary, and text on request), BVH and the pelvis path; the energy plot
    const std::string source = std::filesystem::path(input_name).filename().string();
    if (!silo::pipeline::write_animation(track, world, out_dir, gltf_text, err) ||
        !silo::pipeline::write_energy_svg(track, agreement, (out / "energy.svg").string(), "per-frame energy: " + source, err))
        return sc::fail(tool, err);
    ctx.seconds_export = seconds_since(t0);
    ctx.overlay_on = !overlays ? "none" : overlay_on_mask ? "mask" : "frame";
    ctx.delay_seconds = copt.online.delay_seconds;
    ctx.seconds_read = t_read;
    const std::string pts = silo::pipeline::points20_json(track, source, std::filesystem::path(lib_path).filename().string());
    const std::string rep = silo::pipeline::report_json(track, copt, agreement, world, wopt, ctx);
    if (!sc::write_file_atomic((out / "poses.csv").string(), silo::pipeline::poses_csv(track), err) ||
        !sc::write_file_atomic((out / "points20.json").string(), pts, err) ||
        !sc::write_file_atomic((out / "report.json").string(), rep, err) ||
        (!track.study_convergence_json.empty() &&
         !sc::write_file_atomic((out / "convergence.json").string(), track.study_convergence_json, err)) ||
        (!track.study_prefixes_json.empty() && !sc::write_file_atomic((out / "prefixes.json").string(), track.study_prefixes_json, err)))
        return sc::fail(tool, err);
    if (!quiet)
        std::fprintf(stderr,
                     "%s: %zu frames (%zu skipped) at %.1f frames/s (tracking only), %.2f s in all, mean IoU %.3f over the tracked frames, tracker storage %zu bytes\n"
                     "%s: wrote %s/ poses.csv points20.json report.json track.glb track.bvh trajectory.csv energy.svg%s\n"
                     "%s: view track.glb in any glTF viewer (e.g. Blender: File > Import > glTF 2.0)\n",
                     tool, n, skipped, silo::pipeline::tracking_fps(track), seconds_since(t_start),
                     agreement.summary.tracked.mean(), track.tracker_storage_bytes, tool, out_dir.c_str(),
                     overlays ? " overlays.png overlays/" : "", tool);
    if (summary) std::fputs(silo::pipeline::world_summary_table(source, n, n - skipped, agreement.summary, world).c_str(), stdout);
    return 0;
}
