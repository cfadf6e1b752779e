// silo-track: track the 3-D pose of one person through a video, a folder of
// frames or a folder of silhouette masks by library lookup, Viterbi chaining
// and spline smoothing (paper §2.1-2.4).
//
//   silo-track VIDEO|FRAME_FOLDER|MASK_FOLDER -l LIB.silo -o OUTDIR [options]
//
// Video and frames are segmented first (the pipeline silo-segment runs,
// tools/common/segmentation_pipeline.hpp).  OUTDIR gets poses.csv (frame + the
// 38 parameters, camera-relative), points20.json (the 20 points of interest per
// frame in the input's pixels, the layout of silo-render's truth.json),
// report.json (per-frame energy terms, silhouette agreement (IoU), candidates,
// timings per stage, frames per second), track.glb (animated, skinned figure)
// and track.bvh (the figure placed on the floor in metres, frames first..last tracked, feet locked:
// world_stage.hpp), trajectory.csv (the pelvis on the floor), overlays/ (the fitted silhouette and skeleton over every
// input frame), overlays.png (a contact sheet) and energy.svg (per-frame
// energy).  Every file is written to a temporary name and renamed, so a failed
// run leaves nothing half-written.  --online tracks through silo::frame_tracker
// (include/silo/track/frame_tracker.hpp: commit after the delay, smoothing of
// complete blocks) and prints each pose as soon as it is final.
#include "common/cli.hpp"
#include "common/segmentation_pipeline.hpp"
#include "tracker_feedback.hpp"

#include "silo/body/body_dimensions.hpp"
#include "silo/body/body_model.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/io/body_json.hpp"
#include "silo/io/frame_source.hpp"
#include "silo/io/image_io.hpp"
#include "silo/io/overlay.hpp"
#include "silo/io/points_json.hpp"
#include "silo/io/svg_plot.hpp"
#include "silo/io/track_export.hpp"
#include "silo/io/silo_file_writer.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/pipeline/clip_input.hpp"
#include "silo/pipeline/clip_outputs.hpp"
#include "silo/pipeline/clip_tracker.hpp"
#include "silo/pipeline/library_file.hpp"
#include "silo/track/frame_tracker.hpp"
#include "silo/track/limb_labels.hpp"
#include "silo/track/tracker.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace {

constexpr const char* tool = "silo-track";
using clock_type = std::chrono::steady_clock;
constexpr std::size_t d = silo::pose_parameter_count;

double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

void print_help() {
    std::printf(
        "silo-track - 3-D pose of one person from a fixed-camera video or silhouette masks, by library lookup\n"
        "(paper §2.1-2.4)\n\n"
        "Usage:\n  silo-track INPUT -l LIB.silo -o OUTDIR [options]\n\n"
        "INPUT:\n"
        "  a video file (through ffmpeg), a .y4m file, '-' (y4m on stdin), a folder or quoted glob of frames,\n"
        "  or a folder of silhouette masks (nonzero = person).  A folder whose first image is strictly\n"
        "  black-and-white (every pixel 0 or 255) is taken as masks, any other as frames to segment;\n"
        "  --masks or --segment says which outright.  report.json names the choice (\"input_kind\").\n"
        "  Video and frames are segmented as silo-segment does, with the same options (below).\n\n"
        "Tracking:\n"
        "  -l, --library LIB   the silhouette library (silo-pack; required)\n"
        "  -o, --output DIR    output folder (created; poses.csv, points20.json, report.json, ...)\n"
        "  --masks             INPUT is masks: do not segment\n"
        "  --segment           INPUT is frames: segment them even if the first looks like a mask\n"
        "  --hits K            library hits per frame (default 50; 30 with --online and the body pass)\n"
        "  --lambda L          weight of the motion term against the silhouette term (default 0.5)\n"
        "  --no-jumps          do not add kinetic jumps (left-right mirrored candidates)\n"
        "  --second-order      the first pass chains with the change of velocity too (Delta(2), pairs of\n"
        "                      candidates as states; resolves legs crossing in side views; about K times slower).\n"
        "                      Batch default: a first-order first pass (the second pass is second order);\n"
        "                      online default: second order.  --first-order: first order online too\n"
        "  --lambda2 L         weight of the velocity-change term (default 1)\n"
        "  --no-relabel        keep the chain's left and right as they are.  By default every chained pose's\n"
        "                      legs and arms are relabelled where that makes them move smoothly (a limb does not\n"
        "                      jump across the body) and, in a steady walk or run, where the legs came together and\n"
        "                      parted again with the same foot in front (a crossing the chain turned back); the\n"
        "                      view must not see the difference (include/silo/track/limb_labels.hpp)\n"
        "  --no-stride-labels  relabel by smoothness alone (not by the strides' alternation)\n"
        "  --label-lag N       frames after a frame that its labels are decided (default 8; 0..30); online the\n"
        "                      lines wait that much longer\n\n"
        "The performer's body (docs/tracking-foreign.md; on by default):\n"
        "  the body is calibrated on the frames the first chain matched best (segment lengths, widths,\n"
        "  girths, by damped least squares jointly with those frames' poses); a second, second-order pass\n"
        "  lays every hit onto its mask with that body and chains the best --body-hits of them; the body is\n"
        "  calibrated again; then every frame's pose is fitted to its mask.  report.json records the body\n"
        "  (\"body\"), and poses.csv, points20.json, track.glb and track.bvh are on it.  Online: the body is\n"
        "  calibrated over the first --calibration-seconds (the output waits for it), then held.\n"
        "  --no-calibrate      keep the start body (the capture convention's, or --body)\n"
        "  --no-fit            do not fit each frame's pose to its mask\n"
        "  --body BODY.json    start from this body (silo-mocap body, a report.json, silo-render's truth.json)\n"
        "  --landmarks L       mocap (default): the joints where capture skeletons put them (CMU's root above\n"
        "                      the hips, its neck joint below the shoulders); model: where the standard figure\n"
        "                      has them (the convention of silo-render's truth.json)\n"
        "  --body-hits N       hits the second pass chains (default 20; 0: no second pass)\n"
        "  --body-placed N     lay on with the body only the best N hits by the library's zeta, then keep\n"
        "                      --body-hits of them (faster; default 0: all, the more accurate on bodies not seen)\n"
        "  --calibration-frames N  frames the body is fitted on (default 12, at most 16)\n"
        "  --calibration-seconds S online: calibrate on the frames of the first S seconds (default 2)\n"
        "  --fit-iterations N  damped least-squares iterations of each frame's fit (default 4)\n"
        "  --fit-depth-sd PX   prior spread of each part's depth about the library pose's (default 1 px)\n\n"
        "  --lookup-memory M   per-view (4 bytes a library view, fastest; the default in batch) or bounded\n"
        "                      (53 KB whatever the library; the default with --online): the same hits\n"
        "  --restricted        search only near the last frame's hits (the library's neighbour table, paper Fig. 5),\n"
        "                      with a whole-library scan every --full-every frames and when the match turns poor\n"
        "  --full-every N      with --restricted: whole-library scan every N frames (default 0 = only to start or recover)\n"
        "  --no-smooth         write the chained poses without spline smoothing\n"
        "  --refine            refine the smoothed track against the masks (paper §2.4, Eq. 6): Nelder-Mead\n"
        "                      over each spline block's offsets and rates of the side-visible joints; slow\n"
        "                      (batch only; with --refine-evals 600 about 10x the tracking time)\n"
        "  --refine-evals N    energy evaluations per block (default 300)\n"
        "  --block N           spline block length in frames (default 11)\n"
        "  --overlap N         spline block overlap in frames (default 5)\n"
        "  --fps F             frame rate, for --delay and the glTF/BVH timing (default: the video's, else 30)\n"
        "  --oracle TRUTH      research: instead of the chain, pick in every frame the candidate closest to\n"
        "                      the truth (points20 layout, e.g. silo-render's truth.json): the retrieval's upper bound\n"
        "  --study-convergence N  research (paper Fig. 13): decode the first-order chain N times, the first\n"
        "                      frame forced to a random library pose; writes convergence.json (batch only)\n"
        "  --study-prefixes    research (paper Fig. 14): decode every prefix of the clip alone; writes\n"
        "                      prefixes.json (batch only)\n"
        "  --seed S            random seed of --study-convergence (default 1)\n\n"
        "Online:\n"
        "  --online            track while the frames arrive (works with '-'): each frame's pose is committed\n"
        "                      --delay after it, its labels --label-lag frames later, and never changes; its line\n"
        "                      (the poses.csv columns) is printed once final: at once with --no-smooth, else when\n"
        "                      the spline blocks around it are complete too (--block to 2 x --block - --overlap - 1\n"
        "                      frames later: 11-16).\n"
        "                      At the end, OUTDIR gets the same files as a batch run (its poses.csv rows equal\n"
        "                      the printed lines).  Either chain (first or --second-order).\n"
        "  --delay SECONDS     commit delay (default 0.5; frames = SECONDS x frame rate)\n"
        "  --online-out FILE   print the online lines to FILE instead of stdout (written as they come)\n\n"
        "Outputs:\n"
        "  --feedback          segment each frame with the last frame's fitted silhouette as a prior (video\n"
        "                      and frames only; see docs/segmentation.md for what it does and costs)\n"
        "  --save-masks        also write the masks used to OUTDIR/masks/ (mask_NNNNNN.png, by frame number)\n"
        "  --save-fitted       also write the fitted silhouettes to OUTDIR/fitted/ (fitted_NNNNNN.png, 0/255)\n"
        "  --overlay-on frame|mask  draw the overlays over the input frames (default; colour for video) or\n"
        "                      over the masks (video on stdin, which cannot be read again, always uses masks)\n"
        "  --gltf              also write track.gltf + track.bin (text glTF) beside track.glb\n"
        "  --no-overlays       do not write overlays/ and overlays.png (faster on long clips)\n"
        "  --quiet             no progress bar or summary\n"
        "  --summary           print a short table: frames tracked, mean IoU, feet on the floor, foot skate,\n"
        "                      and for walks speed, stride length and cadence (stdout; also in report.json)\n\n"
        "World (track.glb, track.bvh, trajectory.csv; report.json \"world\" and \"gait\"):\n"
        "  the figure stands on a ground line fitted to its foot contacts, in metres from one image scale\n"
        "  per clip (frames cut by the image edge never set it); only the frames from the first to the last\n"
        "  tracked one are animated; foot skate is measured per contact and removed by the legs alone.\n"
        "  --stature M         the person's height in metres (default: the tracked body's, 1.75 m standard)\n"
        "  --elevation DEG     the camera looks down by DEG degrees (default: estimated from the ground line\n"
        "                      and the walking direction; 0 when the walk is across the view)\n"
        "  --no-foot-lock      export the placed figure without removing foot skate\n\n");
    std::fputs(silo::cli::segmentation_help(), stdout);
    std::printf(
        "\nExamples:\n"
        "  silo-render data/eval/mocap/asf-amc/16/16_15.amc -o out/walk --frames 100\n"
        "  silo-track out/walk -l out/quickstart/default.silo -o out/walk-track\n"
        "  silo-eval out/walk-track/points20.json out/walk/truth.json\n"
        "  silo-track walk.avi -l default.silo -o out/walk-track --background plate:empty-scene.avi\n"
        "  ffmpeg -i walk.mp4 -f yuv4mpegpipe - | silo-track - -l default.silo -o out/live --online > poses.csv\n");
}

using silo::pipeline::input_kind;

// The online stream's lines: frame_tracker::next_pose() says when a frame's pose is final (its
// state committed, the next real frame committed when it was skipped, and with smoothing every
// spline block around it complete: the batch's value, yaw up to rounding).  At the end of the
// stream the rest are printed from the batch smoothing of the whole clip, which poses.csv holds.
class online_lines {
public:
    explicit online_lines(std::FILE* out) : out_(out) {}
    void line(std::size_t f, const silo::pose_vector& q) {
        row_.clear();
        if (emitted_ == 0) row_ = silo::pipeline::pose_csv_header(); // with the first line: an empty stream prints nothing
        silo::pipeline::append_pose_csv_row(row_, f, q);
        std::fwrite(row_.data(), 1, row_.size(), out_);
        std::fflush(out_);
        ++emitted_;
    }
    std::size_t emitted() const { return emitted_; }

private:
    std::FILE* out_;
    std::size_t emitted_ = 0;
    std::string row_;
};

// Frames pushed in batch mode when the length of a stream is not known beforehand.
constexpr std::size_t max_stream_frames = 20000, max_stream_frames_second_order = 2000;

} // namespace

int main(int argc, char** argv) {
    std::string input, lib_path, out_dir, online_out;
    silo::tracker_options topt;
    topt.lambda = 0.5f;  // measured with the body pass (docs/tracking-foreign.md): 0.5 beats 1 on the side walks
    topt.lambda2 = 1.0f; // the second-order chain, the second pass's by default
    silo::spline_options sopt;
    silo::cli::segmentation_options seg_opt;
    bool quiet = false, smooth = true, online = false, save_masks = false, save_fitted = false, overlay_on_mask = false;
    int forced_kind = -1;
    std::string oracle_path;
    double fps = 0, delay_s = 0.5;
    bool gltf_text = false, overlays = true, refine = false;
    silo::refine_options ropt;
    silo::pipeline::fit_track_options fopt;
    bool calibrate = true, fit_frames = true, model_landmarks = false;
    std::size_t body_hits = 20; // pass 2: the best hits by the body's zeta (0: no second pass)
    std::size_t body_placed = silo::tracker<128>::default_placed_hits; // of the hits, those laid on with the body (0: all)
    double calibration_seconds = 2.0; // online: the body is calibrated on the frames of the first seconds
    bool hits_given = false;
    bool order_given = false;         // --first-order / --second-order; else batch: first (the second pass is second), online: second
    std::string body_path;
    long study_runs = 0, study_seed = 1;
    bool study_prefixes = false, feedback = false;
    silo::cli::feedback_state fitted_prior;
    silo::pipeline::world_stage_options wopt; // world placement (world_stage.hpp)
    bool summary = false;
    std::string lookup_memory; // per-view, bounded, or empty: per-view in batch, bounded online
    bool relabel = true; // one left and one right through the clip (limb_labels.hpp)
    std::size_t label_lag = 8;
    silo::limb_label_options lopt; // --no-stride-labels
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        bool handled = false;
        if (int rc = silo::cli::parse_segmentation_option(tool, argc, argv, i, seg_opt, handled)) return rc;
        if (handled) continue;
        auto need = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
        auto num = [&](double& v, double lo, double hi) {
            const char* s = need();
            if (!s) return false;
            char* e = nullptr;
            v = std::strtod(s, &e);
            return e && !*e && v >= lo && v <= hi;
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
            forced_kind = 1;
        } else if (a == "--segment") {
            forced_kind = 0;
        } else if (a == "--hits") {
            if (!num(x, 1, 64) || x != std::floor(x)) return silo::cli::usage_error(tool, "--hits needs 1..64");
            topt.lookup.hits = topt.lookup.min_hits = std::size_t(x);
            hits_given = true;
        } else if (a == "--lambda") {
            if (!num(x, 0, 1e6)) return silo::cli::usage_error(tool, "--lambda needs a number >= 0");
            topt.lambda = float(x);
        } else if (a == "--second-order") {
            topt.second_order = true;
            order_given = true;
        } else if (a == "--first-order") {
            topt.second_order = false;
            order_given = true;
        } else if (a == "--lambda2") {
            if (!num(x, 0, 1e6)) return silo::cli::usage_error(tool, "--lambda2 needs a number >= 0");
            topt.lambda2 = float(x);
        } else if (a == "--label-lag") {
            if (!num(x, 0, double(silo::limb_labeller::max_lag)) || x != std::floor(x))
                return silo::cli::usage_error(tool, "--label-lag needs 0.." + std::to_string(silo::limb_labeller::max_lag) + " frames");
            label_lag = std::size_t(x);
        } else if (a == "--no-relabel") {
            relabel = false;
        } else if (a == "--no-stride-labels") {
            lopt.strides = false;
        } else if (a == "--no-jumps") {
            topt.kinetic_jumps = false;
        } else if (a == "--lookup-memory") {
            const char* v = need();
            if (!v || (std::string(v) != "per-view" && std::string(v) != "bounded"))
                return silo::cli::usage_error(tool, "--lookup-memory needs per-view or bounded");
            lookup_memory = v;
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
        } else if (a == "--body") {
            const char* v = need();
            if (!v) return silo::cli::usage_error(tool, "--body needs BODY.json");
            body_path = v;
        } else if (a == "--landmarks") {
            const char* v = need();
            if (!v || (std::string(v) != "mocap" && std::string(v) != "model"))
                return silo::cli::usage_error(tool, "--landmarks needs mocap or model");
            model_landmarks = std::string(v) == "model";
        } else if (a == "--no-calibrate") {
            calibrate = false;
        } else if (a == "--no-fit") {
            fit_frames = false;
        } else if (a == "--body-hits") {
            if (!num(x, 0, 64) || x != std::floor(x)) return silo::cli::usage_error(tool, "--body-hits needs 0..64");
            body_hits = std::size_t(x);
        } else if (a == "--body-placed") {
            if (!num(x, 0, 128) || x != std::floor(x)) return silo::cli::usage_error(tool, "--body-placed needs 0..128");
            body_placed = std::size_t(x);
        } else if (a == "--calibration-seconds") {
            if (!num(calibration_seconds, 0, 3600)) return silo::cli::usage_error(tool, "--calibration-seconds needs seconds >= 0");
        } else if (a == "--calibration-frames") {
            if (!num(x, 1, 16) || x != std::floor(x)) return silo::cli::usage_error(tool, "--calibration-frames needs 1..16");
            fopt.calibration_frames = std::size_t(x);
        } else if (a == "--fit-depth-sd") {
            if (!num(x, 0, 100)) return silo::cli::usage_error(tool, "--fit-depth-sd needs pixels >= 0");
            fopt.frame_fit.depth_sd_px = fopt.calibration.fit.depth_sd_px = x;
        } else if (a == "--fit-iterations") {
            if (!num(x, 1, 100) || x != std::floor(x)) return silo::cli::usage_error(tool, "--fit-iterations needs 1..100");
            fopt.frame_fit.iterations = int(x);
        } else if (a == "--feedback") {
            feedback = true;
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
        } else if (a == "--fps") {
            if (!num(fps, 0.1, 10000)) return silo::cli::usage_error(tool, "--fps needs frames per second (0.1..10000)");
        } else if (a == "--online") {
            online = true;
        } else if (a == "--delay") {
            if (!num(delay_s, 0, 3600)) return silo::cli::usage_error(tool, "--delay needs seconds (0..3600)");
        } else if (a == "--online-out") {
            const char* v = need();
            if (!v) return silo::cli::usage_error(tool, "--online-out needs FILE");
            online_out = v;
        } else if (a == "--save-masks") {
            save_masks = true;
        } else if (a == "--save-fitted") {
            save_fitted = true;
        } else if (a == "--overlay-on") {
            const char* v = need();
            if (!v || (std::string(v) != "frame" && std::string(v) != "mask"))
                return silo::cli::usage_error(tool, "--overlay-on needs frame or mask");
            overlay_on_mask = std::string(v) == "mask";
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
        } else if (a == "--summary") {
            summary = true;
        } else if (a == "--stature") {
            if (!num(x, 0.5, 2.5)) return silo::cli::usage_error(tool, "--stature needs metres (0.5..2.5)");
            wopt.placement.stature = x;
        } else if (a == "--elevation") {
            if (!num(x, -30, 80)) return silo::cli::usage_error(tool, "--elevation needs degrees (-30..80)");
            wopt.placement.elevation = x * std::numbers::pi / 180.0;
        } else if (a == "--no-foot-lock") {
            wopt.lock_feet = false;
        } else if (a != "-" && !a.empty() && a[0] == '-') {
            return silo::cli::usage_error(tool, "unknown option " + a);
        } else {
            if (!input.empty()) return silo::cli::usage_error(tool, "more than one input");
            input = a;
        }
    }
    if (input.empty()) return silo::cli::usage_error(tool, "missing INPUT (a video, '-', a folder of frames or of masks)");
    if (lib_path.empty()) return silo::cli::usage_error(tool, "missing -l LIB.silo (build one with silo-pack)");
    if (out_dir.empty()) return silo::cli::usage_error(tool, "missing -o OUTDIR");
    if (sopt.overlap >= sopt.block_length) return silo::cli::usage_error(tool, "--overlap must be smaller than --block");
    if (online && !oracle_path.empty()) return silo::cli::usage_error(tool, "--oracle needs the whole clip: drop --online");
    if (refine && !smooth) return silo::cli::usage_error(tool, "--refine works on the smoothed track: drop --no-smooth");
    if (online && refine) return silo::cli::usage_error(tool, "--refine works on the whole clip: drop --online");
    if (online && (study_runs > 0 || study_prefixes))
        return silo::cli::usage_error(tool, "--study-convergence and --study-prefixes need the whole clip: drop --online");
    if (!online && !online_out.empty()) return silo::cli::usage_error(tool, "--online-out needs --online");
    if (int rc = silo::cli::finish_segmentation_options(tool, seg_opt)) return rc;
    const auto t_start = clock_type::now();
    // The pipeline's options, one struct a stage (silo/pipeline/clip_tracker.hpp).
    silo::pipeline::clip_options copt;
    copt.chain.tracker = topt;
    if (hits_given) copt.chain.hits = topt.lookup.hits;
    if (order_given) copt.chain.second_order = topt.second_order;
    if (!lookup_memory.empty()) copt.chain.per_view_lookup = lookup_memory == "per-view";
    copt.body.calibrate = calibrate;
    copt.body.fit_frames = fit_frames;
    copt.body.model_landmarks = model_landmarks;
    copt.body.second_pass_hits = body_hits;
    copt.body.placed_hits = body_placed;
    copt.body.calibration_seconds = calibration_seconds;
    copt.body.fit = fopt;
    copt.labels.relabel = relabel;
    copt.labels.lag = label_lag;
    copt.labels.limbs = lopt;
    copt.smooth.enabled = smooth;
    copt.smooth.spline = sopt;
    copt.refine.enabled = refine;
    copt.refine.refine = ropt;
    copt.online.enabled = online;
    copt.online.delay_seconds = delay_s;
    copt.studies.convergence_runs = study_runs;
    copt.studies.seed = study_seed;
    copt.studies.prefixes = study_prefixes;
    if (!body_path.empty()) {
        silo::body_proportions b;
        if (const auto r = silo::io::read_body_json(body_path, b); !r) return silo::cli::fail(tool, r.description());
        copt.body.start_body = b;
    }
    silo::io::points_file truth;
    if (!oracle_path.empty()) {
        if (const auto r = silo::io::read_points_json(oracle_path, truth); !r) return silo::cli::fail(tool, r.description());
        copt.oracle = &truth;
    }

    // Library, mapped in place.
    silo::pipeline::library_file library;
    silo::pipeline::pipeline_error perr;
    if (!library.open(lib_path, perr)) return silo::cli::fail(tool, perr);
    const silo::pose_library_view& lib = library.view();
    std::string err;

    // Frames: masks read as they are, anything else segmented (silo/pipeline/clip_input.hpp).
    silo::pipeline::input_options iopt;
    iopt.segmentation = seg_opt;
    if (forced_kind == 1) iopt.kind = input_kind::masks;
    if (forced_kind == 0) iopt.kind = input_kind::frames;
    silo::pipeline::clip_input in;
    std::unique_ptr<silo::cli::progress> seg_bar;
    if (!in.open(input, iopt, silo::cli::tool_messages(tool, quiet, seg_bar), perr)) return silo::cli::fail(tool, perr);
    seg_bar.reset();
    const input_kind kind = in.kind();
    const std::string& input_name = in.name();
    silo::pipeline::segmentation_pipeline& seg = in.segmentation();
    const int width = in.width(), height = in.height();
    if (fps <= 0) fps = in.fps() > 0 ? in.fps() : 30;

    // Batch: the clip's length is the tracker's window.
    std::size_t window = 0;
    if (!online) {
        std::int64_t known = -1;
        if (!in.frames_to_come(known, perr)) return silo::cli::fail(tool, perr);
        if (known < 0) known = std::int64_t(topt.second_order ? max_stream_frames_second_order : max_stream_frames);
        if (known == 0) return silo::cli::fail(tool, input_name + ": no frames to track");
        window = std::size_t(known);
    }
    std::error_code ec;
    const auto out = std::filesystem::path(out_dir);
    if (save_masks) {
        std::filesystem::create_directories(out / "masks", ec);
        if (ec) return silo::cli::fail(tool, "cannot create " + (out / "masks").string() + ": " + ec.message());
    }
    std::FILE* online_stream = stdout;
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> online_file(nullptr, &std::fclose);
    if (online && !online_out.empty() && online_out != "-") {
        online_file.reset(std::fopen(online_out.c_str(), "w"));
        if (!online_file) return silo::cli::fail(tool, "cannot write " + online_out + ": " + std::strerror(errno));
        online_stream = online_file.get();
    }
    online_lines lines(online_stream);
    copt.online.on_final_pose = [&](std::size_t f, const silo::pose_vector& q) { lines.line(f, q); };

    silo::pipeline::clip_tracker trk;
    if (!trk.start(lib, width, height, window, fps, copt, err)) return silo::cli::fail(tool, err);
    if (topt.restricted.enabled && lib.neighbours().empty() && !quiet)
        std::fprintf(stderr, "%s: warning: %s has no neighbour table (silo-pack --neighbours): --restricted searches only "
                             "the last frame's poses\n", tool, lib_path.c_str());

    const silo::body_dimensions dims = silo::standard_body_dimensions();
    std::vector<std::uint8_t> mask;
    double t_read = 0;
    const std::int64_t expected = online ? in.source().frame_count() : std::int64_t(window);
    silo::cli::progress bar("tracking", expected > 0 ? std::size_t(expected) : 0, quiet);
    std::size_t skipped = 0, pushed = 0;
    std::string png;
    silo::io::frame& fr = in.frame();
    for (std::size_t f = 0;; ++f) {
        auto t0 = clock_type::now();
        bool got = false;
        if (!in.next(mask, got, perr)) return silo::cli::fail(tool, perr);
        if (!got) break;
        if (!online && f >= window)
            return silo::cli::fail(tool, input_name + ": more than " + std::to_string(window) + " frames from a stream",
                                   "track it with --online, or only the first N frames with --frames N");
        if (save_masks) {
            char name[40];
            std::snprintf(name, sizeof name, "mask_%06lld.png", static_cast<long long>(fr.number));
            if (!silo::io::encode_png(mask.data(), width, height, 1, width, png) ||
                !silo::cli::write_file_atomic((out / "masks" / name).string(), png, err))
                return silo::cli::fail(tool, err.empty() ? "cannot encode the mask of frame " + std::to_string(fr.number) : err);
        }
        t_read += seconds_since(t0);
        silo::tracker_frame_report report;
        if (!trk.push({mask.data(), width, height}, fr.number, fr.name, report, err)) return silo::cli::fail(tool, err);
        if (feedback && kind != input_kind::masks)
            silo::cli::feed_back_silhouette(trk.chain(), f, report, dims, width, height, fitted_prior, seg);
        ++pushed;
        if (report.status == silo::tracker_status::skipped) ++skipped;
        else if (report.status != silo::tracker_status::ok)
            return silo::cli::fail(tool, input_name + ": frame " + std::to_string(fr.number) + ": " + silo::to_string(report.status));
        bar.update(f + 1);
    }
    bar.finish();
    if (pushed == 0)
        return silo::cli::fail(tool, kind == input_kind::masks ? input_name + ": no mask images (.png, .pgm, ...) to track"
                                                               : input_name + ": no frames to track");
    if (skipped == pushed) return silo::cli::fail(tool, input_name + ": no frame has a usable silhouette (all masks empty or tiny)");

    // The rest of the pipeline: chain, body pass, labels, smoothing, refinement.
    silo::pipeline::clip_track track;
    if (!trk.finish(track, err)) return silo::cli::fail(tool, err);
    online_file.reset();
    const std::size_t n = track.size();

    // Agreement of the fitted silhouette with the observed one (IoU), and the overlays: over the
    // input's own frames (read again) unless they are masks anyway or cannot be read twice.
    auto t0 = clock_type::now();
    std::filesystem::create_directories(out_dir, ec);
    if (ec) return silo::cli::fail(tool, "cannot create " + out_dir + ": " + ec.message());
    std::unique_ptr<silo::io::frame_source> again;
    if (overlays && kind != input_kind::masks && !overlay_on_mask) {
        if (in.source().can_rewind()) {
            if (const auto r = silo::io::open_frame_source(input, again, silo::cli::frame_source_options_for(seg_opt)); !r)
                return silo::cli::fail(tool, r.description());
            if (int rc = silo::cli::skip_frames(tool, *again, seg_opt.start)) return rc;
        } else {
            overlay_on_mask = true;
            if (!quiet) std::fprintf(stderr, "%s: note: %s can be read only once: the overlays are drawn over the masks\n", tool, input_name.c_str());
        }
    }
    if (kind == input_kind::masks) overlay_on_mask = true;
    std::vector<silo::io::image8> sheet;
    const std::size_t sheet_count = std::min<std::size_t>(n, 16);
    if (overlays) std::filesystem::create_directories(out / "overlays", ec);
    if (ec) return silo::cli::fail(tool, "cannot create " + (out / "overlays").string() + ": " + ec.message());
    if (save_fitted) std::filesystem::create_directories(out / "fitted", ec);
    if (ec) return silo::cli::fail(tool, "cannot create " + (out / "fitted").string() + ": " + ec.message());
    silo::io::image8 img;
    silo::cli::progress bar2("overlays", n, quiet || !overlays);
    std::string visit_error;
    auto draw = [&](std::size_t f, const std::vector<std::uint8_t>& observed, const std::vector<std::uint8_t>& fitted) {
        if (save_fitted) {
            char name[40];
            std::snprintf(name, sizeof name, "fitted_%06lld.png", static_cast<long long>(track.frames[f].number));
            if (!silo::io::encode_png(fitted.data(), width, height, 1, width, png) ||
                !silo::cli::write_file_atomic((out / "fitted" / name).string(), png, err)) {
                visit_error = err.empty() ? "cannot encode the fitted silhouette of frame " + std::to_string(f) : err;
                return false;
            }
        }
        if (!overlays) return true;
        img.width = width;
        img.height = height;
        if (overlay_on_mask) {
            img.channels = 1;
            img.pixels = observed;
        } else {
            bool got = false;
            if (const auto r = again->next(fr, got); !r) {
                visit_error = r.description();
                return false;
            }
            if (!got || fr.width != width || fr.height != height) {
                visit_error = input_name + " gave different frames on the second reading";
                return false;
            }
            img.channels = 3;
            img.pixels = fr.rgb;
        }
        silo::io::image8 ov;
        silo::io::overlay_style style;
        style.silhouette = style.skeleton = track.tracked(f); // nothing drawn where nothing was tracked
        if (!silo::io::render_pose_overlay(img, track.body, track.poses[f], ov, visit_error, style)) return false;
        char name[64];
        std::snprintf(name, sizeof name, "overlay_%05zu.png", f);
        if (!silo::io::write_png_file((out / "overlays" / name).string(), ov, visit_error)) return false;
        if (sheet_count && (f * sheet_count) / n != ((f + 1) * sheet_count) / n) sheet.push_back(std::move(ov));
        bar2.update(f + 1);
        return true;
    };
    silo::pipeline::clip_agreement agreement;
    if (!silo::pipeline::measure_agreement(track, agreement, draw)) return silo::cli::fail(tool, visit_error);
    bar2.finish();
    if (overlays && !sheet.empty()) {
        silo::io::image8 contact;
        if (!silo::io::make_contact_sheet(sheet, contact, err) ||
            !silo::io::write_png_file((out / "overlays.png").string(), contact, err))
            return silo::cli::fail(tool, err);
    }
    silo::pipeline::report_context ctx;
    ctx.seconds_overlays = seconds_since(t0);

    // World placement (world_stage.hpp): on the floor, in metres, frames first..last tracked, feet locked.
    t0 = clock_type::now();
    silo::pipeline::world_stage_result world;
    if (!silo::pipeline::place_in_world(track, agreement, wopt, world, err)) return silo::cli::fail(tool, err);
    ctx.seconds_world = seconds_since(t0);

    // Exports: glTF (binary, and text on request), BVH and the pelvis path; the energy plot.
    t0 = clock_type::now();
    if (!silo::pipeline::write_animation(track, world, out_dir, gltf_text, err) ||
        !silo::pipeline::write_energy_svg(track, agreement, (out / "energy.svg").string(),
                                          "per-frame energy: " + std::filesystem::path(input_name).filename().string(), err))
        return silo::cli::fail(tool, err);
    ctx.seconds_export = seconds_since(t0);

    // Outputs.
    ctx.input = input_name;
    ctx.library = lib_path;
    ctx.input_kind = to_string(kind);
    ctx.background = kind == input_kind::masks ? "none" : seg.mode_name();
    ctx.overlay_on = !overlays ? "none" : overlay_on_mask ? "mask" : "frame";
    ctx.library_views = lib.views().size();
    ctx.library_neighbours = lib.neighbours().max_neighbours();
    ctx.delay_seconds = delay_s;
    ctx.seconds_read = t_read;
    ctx.seconds_segment_decode = kind == input_kind::masks ? 0.0 : seg.timings().decode;
    ctx.seconds_segment = kind == input_kind::masks ? 0.0 : seg.timings().segment + seg.timings().model;
    const std::string pts = silo::pipeline::points20_json(track, std::filesystem::path(input_name).filename().string(),
                                                          std::filesystem::path(lib_path).filename().string());
    const std::string rep = silo::pipeline::report_json(track, copt, agreement, world, wopt, ctx);
    if (!silo::cli::write_file_atomic((out / "poses.csv").string(), silo::pipeline::poses_csv(track), err) ||
        !silo::cli::write_file_atomic((out / "points20.json").string(), pts, err) ||
        !silo::cli::write_file_atomic((out / "report.json").string(), rep, err))
        return silo::cli::fail(tool, err);
    if (!track.study_convergence_json.empty() &&
        !silo::cli::write_file_atomic((out / "convergence.json").string(), track.study_convergence_json, err))
        return silo::cli::fail(tool, err);
    if (!track.study_prefixes_json.empty() &&
        !silo::cli::write_file_atomic((out / "prefixes.json").string(), track.study_prefixes_json, err))
        return silo::cli::fail(tool, err);
    const double mean_iou = agreement.summary.tracked.mean();
    if (!quiet)
        std::fprintf(stderr,
                     "%s: %zu frames (%zu skipped) at %.1f frames/s (tracking only), %.2f s in all, mean IoU %.3f over the tracked frames, tracker storage %zu bytes\n"
                     "%s: wrote %s/ poses.csv points20.json report.json track.glb track.bvh trajectory.csv energy.svg%s\n"
                     "%s: view track.glb in any glTF viewer (e.g. Blender: File > Import > glTF 2.0)\n",
                     tool, n, skipped, silo::pipeline::tracking_fps(track), seconds_since(t_start), mean_iou,
                     track.tracker_storage_bytes, tool, out_dir.c_str(), overlays ? " overlays.png overlays/" : "", tool);
    if (summary)
        std::fputs(silo::pipeline::world_summary_table(std::filesystem::path(input_name).filename().string(), n, n - skipped,
                                                       agreement.summary, world).c_str(), stdout);
    return 0;
}
