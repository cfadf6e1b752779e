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
#include "chain_studies.hpp"
#include "fit_track.hpp"
#include "refine_track.hpp"
#include "world_stage.hpp"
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

enum class input_kind { masks, frames, video };
const char* to_string(input_kind k) { return k == input_kind::masks ? "masks" : k == input_kind::frames ? "frames" : "video"; }

/// Every pixel 0 or 255 and grey: a mask, not a photograph.
bool strictly_binary(const silo::io::image8& img) {
    const int c = img.channels;
    for (std::size_t i = 0; i + std::size_t(c) <= img.pixels.size(); i += std::size_t(c)) {
        const std::uint8_t v = img.pixels[i];
        if (v != 0 && v != 255) return false;
        for (int k = 1; k < std::min(c, 3); ++k)
            if (img.pixels[i + std::size_t(k)] != v) return false;
    }
    return true;
}

/// forced: 1 masks, 0 frames, -1 decide.  Folders and globs are looked at; files and '-' are video.
input_kind classify_input(const std::string& input, int forced) {
    if (forced == 1) return input_kind::masks;
    std::error_code ec;
    const bool folder = std::filesystem::is_directory(input, ec) || input.find_first_of("*?[") != std::string::npos;
    if (!folder || input == "-") return input_kind::video;
    if (forced == 0) return input_kind::frames;
    std::vector<silo::io::image_list_entry> list;
    if (!silo::io::list_image_files(input, list) || list.empty()) return input_kind::masks; // opening says what is wrong
    silo::io::image8 img;
    silo::io::image_read_options ro;
    ro.max_pixels = silo::cli::max_frame_pixels;
    if (!silo::io::read_image(list.front().path, img, ro)) return input_kind::masks;
    return strictly_binary(img) ? input_kind::masks : input_kind::frames;
}

/// Masks kept for the IoU and overlay pass, run-length coded (a silhouette is a few runs a row).
void encode_runs(const std::vector<std::uint8_t>& m, std::vector<std::uint32_t>& runs) {
    runs.clear();
    bool on = false;
    std::uint32_t len = 0;
    for (const std::uint8_t v : m) {
        if ((v != 0) != on) {
            runs.push_back(len);
            on = !on;
            len = 0;
        }
        ++len;
    }
    runs.push_back(len);
}
void decode_runs(const std::vector<std::uint32_t>& runs, std::vector<std::uint8_t>& m) {
    std::size_t i = 0;
    bool on = false;
    for (const std::uint32_t len : runs) {
        std::fill_n(m.begin() + std::ptrdiff_t(i), len, std::uint8_t(on ? 255 : 0));
        i += len;
        on = !on;
    }
}

void append_pose_row(std::string& csv, std::size_t f, const double* q) {
    csv += std::to_string(f);
    for (std::size_t j = 0; j < d; ++j) {
        char buf[32];
        std::snprintf(buf, sizeof buf, ",%.9g", q[j]);
        csv += buf;
    }
    csv += '\n';
}

std::string pose_header() {
    std::string csv = "frame";
    for (const auto name : silo::pose_parameter_names) {
        csv += ',';
        csv += name;
    }
    csv += '\n';
    return csv;
}

// The online stream's lines: frame_tracker::next_pose() says when a frame's pose is final (its
// state committed, the next real frame committed when it was skipped, and with smoothing every
// spline block around it complete: the batch's value, yaw up to rounding).  At the end of the
// stream the rest are printed from the batch smoothing of the whole clip, which poses.csv holds.
class online_lines {
public:
    explicit online_lines(std::FILE* out) : out_(out) {}
    void line(std::size_t f, const silo::pose_vector& q) {
        double v[d];
        for (std::size_t j = 0; j < d; ++j) v[j] = q[int(j)];
        row_.clear();
        if (emitted_ == 0) row_ = pose_header(); // with the first line: an empty stream prints nothing
        append_pose_row(row_, f, v);
        std::fwrite(row_.data(), 1, row_.size(), out_);
        std::fflush(out_);
        ++emitted_;
    }
    /// End of the stream: the rest from the batch result.
    void emit_rest(const std::vector<silo::pose_vector>& poses) {
        while (emitted_ < poses.size()) line(emitted_, poses[emitted_]);
    }
    std::size_t emitted() const { return emitted_; }

private:
    std::FILE* out_;
    std::size_t emitted_ = 0;
    std::string row_;
};

struct frame_log {
    silo::tracker_frame_report report;
    double seconds = 0;     // push() time
    double zeta = 0;        // chosen candidate's silhouette mismatch (pixels)
    double motion = 0;      // Delta to the previous chosen frame (pixels), 0 for the first
    std::int32_t state = -1;
    std::int64_t number = 0; // the source's frame number
    std::string file;        // the image it came from (empty for video)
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
    silo::cli::fit_track_options fopt;
    bool calibrate = true, fit_frames = true, model_landmarks = false;
    std::size_t body_hits = 20; // pass 2: the best hits by the body's zeta (0: no second pass)
    std::size_t body_placed = silo::tracker<128>::default_placed_hits; // of the hits, those laid on with the body (0: all)
    double calibration_seconds = 2.0; // online: the body is calibrated on the frames of the first seconds
    bool hits_given = false;
    bool order_given = false;         // --first-order / --second-order; else batch: first (the second pass is second), online: second
    silo::cli::fit_track_report online_fit_rep;
    std::string body_path;
    long study_runs = 0, study_seed = 1;
    bool study_prefixes = false, feedback = false;
    silo::cli::feedback_state fitted_prior;
    silo::cli::world_stage_options wopt; // world placement (world_stage.hpp)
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
    // Batch keeps the whole clip anyway: the faster lookup.  Online: the RAM budget (docs/embedded.md).
    topt.lookup.per_view = lookup_memory.empty() ? !online : lookup_memory == "per-view";
    // Online there is one pass: the second-order chain (measured: the first-order one swaps legs on side
    // walks, 10.2 against 3.8 px horizontal on the foreign normal walk).
    if (online && !order_given && (calibrate || fit_frames)) topt.second_order = true;
    // ... over 30 hits: measured more accurate than 50 on the foreign clips (horizontally on all five,
    // vertically and in line of sight on four; walk-16_15-normal 3.80 / 5.29 / 4.93 against
    // 3.96 / 5.46 / 5.39 px), the same on six generator bodies, and the
    // tracker's storage at 320 x 240 and 0.5 s falls from 804 KB to 488 KB (the 512 KB budget of
    // docs/embedded.md: the second-order chain's pair states grow with the square of the hits).
    if (online && !hits_given && topt.second_order && (calibrate || fit_frames)) topt.lookup.hits = topt.lookup.min_hits = 30;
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

    // Frames: masks read as they are, anything else segmented.
    const input_kind kind = classify_input(input, forced_kind);
    const std::string input_name = input == "-" ? std::string("<stdin>") : input;
    std::unique_ptr<silo::io::frame_source> mask_src;
    silo::cli::segmentation_pipeline seg;
    silo::io::frame_source* src = nullptr;
    if (kind == input_kind::masks) {
        if (int rc = silo::cli::open_checked_frame_source(tool, input, seg_opt, mask_src)) return rc;
        if (int rc = silo::cli::skip_frames(tool, *mask_src, seg_opt.start)) return rc;
        src = mask_src.get();
    } else {
        if (int rc = seg.open(tool, input, seg_opt, quiet)) return rc;
        src = &seg.source();
    }
    const int width = src->width(), height = src->height();
    const std::size_t npix = std::size_t(width) * std::size_t(height);
    if (fps <= 0) fps = src->fps() > 0 ? src->fps() : 30;
    const std::size_t delay_frames = std::size_t(std::lround(delay_s * fps));
    const silo::body_dimensions dims = silo::standard_body_dimensions();

    // The tracker's window: delay + 1 frames online, the clip in batch.
    std::size_t window = delay_frames + 1;
    if (!online) {
        std::int64_t known = kind == input_kind::masks ? src->frame_count() : seg.expected_frames();
        if (kind == input_kind::masks && known >= 0) {
            known = std::max<std::int64_t>(0, known - seg_opt.start);
            if (seg_opt.frames > 0) known = std::min<std::int64_t>(known, seg_opt.frames);
        }
        if (known < 0 && src->can_rewind()) { // a video of unknown length: count it (from after --start)
            std::int64_t count = 0;
            if (const auto r = src->skip(std::int64_t{1} << 40, count); !r) return silo::cli::fail(tool, r.description());
            if (const auto r = src->rewind(); !r) return silo::cli::fail(tool, r.description());
            if (int rc = silo::cli::skip_frames(tool, *src, seg_opt.start)) return rc;
            known = count;
            if (seg_opt.frames > 0) known = std::min<std::int64_t>(known, seg_opt.frames);
        }
        if (known < 0) known = std::int64_t(topt.second_order ? max_stream_frames_second_order : max_stream_frames);
        if (known == 0) return silo::cli::fail(tool, input_name + ": no frames to track");
        window = std::size_t(known);
    }
    // Batch: the tracker over the whole clip.  Online: frame_tracker (the tracker with a window of
    // delay + 1 frames, commits, smoothing), fed the masks segmented here, where every background
    // option is at hand.  Its pose ring reaches over gaps of up to max_stream_frames frames.
    using tracker_t = silo::tracker<128>;
    using frame_tracker_t = silo::frame_tracker<128>;
    silo::frame_tracker_options ftopt;
    ftopt.track = topt;
    ftopt.delay_frames = delay_frames;
    ftopt.smooth = smooth;
    ftopt.spline = sopt;
    ftopt.segment = false;
    ftopt.max_gap_frames = max_stream_frames;
    ftopt.relabel = relabel;
    ftopt.labels = lopt;
    ftopt.label_lag = label_lag;
    const std::size_t bytes = online ? frame_tracker_t::tracker_storage(width, height, lib.views().size(), ftopt)
                                     : tracker_t::storage_bytes(width, height, lib.views().size(), window, topt);
    const std::size_t all_bytes = online ? frame_tracker_t::storage_bytes(width, height, lib.views().size(), ftopt) : bytes;
    std::unique_ptr<std::byte[]> storage(new std::byte[all_bytes]);
    std::unique_ptr<tracker_t> trk;
    std::unique_ptr<frame_tracker_t> ft;
    if (online) {
        ft = std::make_unique<frame_tracker_t>();
        if (const auto s = ft->init(lib, dims, width, height, {storage.get(), all_bytes}, ftopt); s != silo::frame_tracker_status::ok)
            return silo::cli::fail(tool, std::string("cannot start the tracker: ") + silo::to_string(s));
    } else {
        trk = std::make_unique<tracker_t>();
        if (const auto s = trk->init(lib, dims, width, height, window, {storage.get(), bytes}, topt); s != silo::tracker_status::ok)
            return silo::cli::fail(tool, std::string("cannot start the tracker: ") + silo::to_string(s));
    }
    if (topt.restricted.enabled && lib.neighbours().empty() && !quiet)
        std::fprintf(stderr, "%s: warning: %s has no neighbour table (silo-pack --neighbours): --restricted searches only "
                             "the last frame's poses\n", tool, lib_path.c_str());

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

    std::vector<frame_log> log;
    std::vector<std::vector<std::uint32_t>> kept_masks;
    std::vector<std::uint8_t> mask(npix);
    std::vector<std::int32_t> path;
    std::vector<double> raw;
    // Online: the frames the last push committed (read before the next push), then the lines now final.
    auto take_committed = [&]() {
        for (std::size_t g = ft->last_committed_first(); g < ft->last_committed_first() + ft->last_committed_count(); ++g) {
            path.push_back(ft->state(g));
            raw.resize((g + 1) * d, 0.0);
            if (ft->state(g) == silo::viterbi_skipped) continue; // interpolated after the loop, as in batch
            const std::span<const double> q = ft->raw_pose(g);
            std::copy(q.begin(), q.end(), raw.begin() + std::ptrdiff_t(g * d));
            log[g].zeta = ft->zeta(g);
        }
    };
    // Online body pass: the body is calibrated on the best of the frames committed in the first
    // --calibration-seconds (their output held meanwhile), then every hit is laid on with it and
    // every committed pose is fitted to its mask (the frame_tracker's pose hook) before it is final.
    struct online_body_state {
        silo::body_proportions body;
        silo::body_dimensions dims;
        bool calibrated = false, fit = false;
        const std::vector<std::vector<std::uint32_t>>* masks = nullptr;
        std::vector<std::uint8_t> buffer;
        std::vector<std::byte> storage, scratch;
        std::unique_ptr<silo::silhouette_fit<16>> fitter;
        silo::silhouette_fit_options options;
        int width = 0, height = 0;
        double seconds = 0;
    } ob;
    const std::size_t calibration_window = std::max<std::size_t>(12, std::size_t(std::lround(calibration_seconds * fps)));
    auto online_hook = [](void* context, std::size_t frame, silo::pose_vector& pose) noexcept {
        auto& st = *static_cast<online_body_state*>(context);
        if (!st.fit || frame >= st.masks->size()) return;
        const auto t = clock_type::now();
        decode_runs((*st.masks)[frame], st.buffer);
        silo::refinement_observation o;
        if (silo::observe_for_refinement({st.buffer.data(), st.width, st.height}, st.storage, st.scratch,
                                         std::size_t(st.width) * std::size_t(st.height), o)) {
            silo::fit_frame fr;
            fr.obs = &o;
            fr.pose = fr.prior = pose;
            if (st.fitter->fit(st.body, std::span<silo::fit_frame>(&fr, 1), st.options).status == silo::fit_status::ok) pose = fr.pose;
        }
        st.seconds += seconds_since(t);
    };
    auto calibrate_online = [&]() -> int {
        if (!online || ob.calibrated || !(calibrate || fit_frames)) return 0;
        const auto t = clock_type::now();
        ob.calibrated = true;
        ob.body = model_landmarks ? silo::standard_body_proportions() : silo::mocap_convention_proportions();
        fopt.calibration.fit.body_prior = silo::body_proportion_ranges(ob.body);
        if (!body_path.empty())
            if (const auto r = silo::io::read_body_json(body_path, ob.body); !r) return silo::cli::fail(tool, r.description());
        const std::size_t m = path.size();
        if (calibrate && m > 0) {
            std::vector<double> poses(m * d);
            std::vector<float> zeta(m, 0.0f);
            for (std::size_t g = 0; g < m; ++g) {
                const std::span<const double> q = ft->raw_pose(g);
                std::copy(q.begin(), q.end(), poses.begin() + std::ptrdiff_t(g * d));
                zeta[g] = ft->zeta(g);
            }
            std::vector<std::uint8_t> cmask(npix);
            auto mask_of = [&](std::size_t g) -> silo::mask_view {
                decode_runs(kept_masks[g], cmask);
                return {cmask.data(), width, height};
            };
            fopt.calibrate = true;
            fopt.fit_frames = false;
            silo::cli::fit_track_report r;
            if (!silo::cli::fit_track(poses, std::span<const std::int32_t>(path.data(), m), zeta, width, height, mask_of, fopt, ob.body, r))
                return silo::cli::fail(tool, "internal error: the calibration failed");
            online_fit_rep.calibration = r.calibration;
            online_fit_rep.calibration_frames = r.calibration_frames;
        }
        ob.dims = silo::make_body_dimensions(ob.body);
        ft->use_body(ob.dims, calibrate ? body_hits : 0, body_placed);
        if (fit_frames) {
            ob.fit = true;
            ob.masks = &kept_masks;
            ob.buffer.resize(npix);
            ob.storage.resize(silo::refinement_observation_bytes(npix));
            ob.scratch.resize(silo::refinement_observe_workspace_bytes(width, height));
            ob.fitter = std::make_unique<silo::silhouette_fit<16>>();
            ob.options = fopt.frame_fit;
            ob.options.pose_parameters = silo::all_pose_parameters;
            ob.width = width;
            ob.height = height;
            ft->set_pose_hook(online_hook, &ob);
            ft->refit(0);
            // The held frames' poses changed: take them again.
            for (std::size_t g = 0; g < path.size(); ++g)
                if (path[g] != silo::viterbi_skipped) {
                    const std::span<const double> q = ft->raw_pose(g);
                    std::copy(q.begin(), q.end(), raw.begin() + std::ptrdiff_t(g * d));
                }
        }
        ft->hold(false);
        online_fit_rep.seconds_calibration = seconds_since(t);
        return 0;
    };
    if (online && (calibrate || fit_frames)) ft->hold(true);
    silo::committed_pose final_pose;
    double t_read = 0, t_track = 0;
    const std::int64_t expected = online ? src->frame_count() : std::int64_t(window);
    silo::cli::progress bar("tracking", expected > 0 ? std::size_t(expected) : 0, quiet);
    std::size_t skipped = 0;
    std::string png;
    silo::io::frame fr;
    for (std::size_t f = 0;; ++f) {
        auto t0 = clock_type::now();
        bool got = false;
        if (kind == input_kind::masks) {
            if (seg_opt.frames > 0 && f >= std::size_t(seg_opt.frames)) break;
            if (const auto r = src->next(fr, got); !r) return silo::cli::fail(tool, r.description());
            if (got && (fr.width != width || fr.height != height))
                return silo::cli::fail(tool, (fr.name.empty() ? input_name : fr.name) + ": " + std::to_string(fr.width) + "x" +
                                                 std::to_string(fr.height) + " differs from the first mask's " +
                                                 std::to_string(width) + "x" + std::to_string(height));
            if (got)
                for (std::size_t i = 0; i < npix; ++i) {
                    const std::uint8_t* p = &fr.rgb[3 * i];
                    mask[i] = (77 * p[0] + 150 * p[1] + 29 * p[2]) >> 8 > 127 ? 255 : 0;
                }
        } else {
            silo::foreground_result fres;
            if (int rc = seg.next(fr, mask, got, fres)) return rc;
        }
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
        kept_masks.emplace_back();
        encode_runs(mask, kept_masks.back());
        log.emplace_back();
        log[f].number = fr.number;
        log[f].file = fr.name;
        t_read += seconds_since(t0);
        t0 = clock_type::now();
        log[f].report = online ? ft->push_mask({mask.data(), width, height}) : trk->push({mask.data(), width, height});
        if (feedback && kind != input_kind::masks) {
            if (online) silo::cli::feed_back_silhouette(ft->tracker_core(), f, log[f].report, dims, width, height, fitted_prior, seg);
            else silo::cli::feed_back_silhouette(*trk, f, log[f].report, dims, width, height, fitted_prior, seg);
        }
        if (online) take_committed();
        // (on frames whose labels are decided: the label lag later than the chain's commit)
        if (online && !ob.calibrated && path.size() >= calibration_window)
            if (int rc = calibrate_online()) return rc;
        log[f].seconds = seconds_since(t0);
        t_track += log[f].seconds;
        if (log[f].report.status == silo::tracker_status::skipped) ++skipped;
        else if (log[f].report.status != silo::tracker_status::ok)
            return silo::cli::fail(tool, input_name + ": frame " + std::to_string(fr.number) + ": " + silo::to_string(log[f].report.status));
        if (online)
            while (ft->next_pose(final_pose)) lines.line(final_pose.frame, final_pose.pose);
        bar.update(f + 1);
    }
    bar.finish();
    const std::size_t n = log.size();
    if (n == 0)
        return silo::cli::fail(tool, kind == input_kind::masks ? input_name + ": no mask images (.png, .pgm, ...) to track"
                                                               : input_name + ": no frames to track");
    if (skipped == n) return silo::cli::fail(tool, input_name + ": no frame has a usable silhouette (all masks empty or tiny)");

    // Chain, then poses.
    auto t0 = clock_type::now();
    if (online) {
        if (!ob.calibrated && (calibrate || fit_frames)) { // a stream shorter than the calibration window: its waiting labels now
            ft->release_labels();
            take_committed();
        }
        if (int rc = calibrate_online()) return rc;
        ft->finish();
        take_committed();
        if (path.size() != n) return silo::cli::fail(tool, "internal error: decoding the chain failed");
    } else {
        path.resize(n);
        if (trk->decode(path) != n) return silo::cli::fail(tool, "internal error: decoding the chain failed");
    }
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
    if (!online) {
        raw.assign(n * d, 0.0);
        for (std::size_t f = 0; f < n; ++f) {
            if (path[f] == silo::viterbi_skipped) continue;
            const silo::pose_vector q = trk->pose(f, path[f]);
            for (std::size_t j = 0; j < d; ++j) raw[f * d + j] = q[int(j)];
            log[f].zeta = trk->candidate(f, path[f]).zeta;
        }
    }
    // Research studies of the chain (batch: every frame's candidates are still in the tracker).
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
    std::vector<double> smoothed(n * d, 0.0);
    silo::motion_weights mw = silo::standard_motion_weights(dims.stature);
    silo::part_motion_state prev_state{}, state{};
    bool have_prev = false;
    for (std::size_t f = 0; f < n; ++f) {
        log[f].state = path[f];
        if (path[f] == silo::viterbi_skipped) continue;
        silo::pose_vector q;
        for (std::size_t j = 0; j < d; ++j) q[int(j)] = raw[f * d + j];
        silo::compute_motion_state(dims, q, state);
        log[f].motion = have_prev ? silo::motion_difference(prev_state, state, mw) : 0.0;
        prev_state = state;
        have_prev = true;
    }
    silo::fill_skipped_poses(path, raw);
    // One left and one right through the clip (limb_labels.hpp): the legs and arms of every
    // tracked frame relabelled (smoothness; strides that alternate), on the final chain's poses.
    silo::relabel_report relabel_rep;
    auto relabel_raw = [&](const silo::body_dimensions& bd) {
        std::unique_ptr<bool[]> tracked(new bool[n]);
        for (std::size_t f = 0; f < n; ++f) tracked[f] = path[f] != silo::viterbi_skipped;
        relabel_rep = silo::relabel_limbs(bd, raw, n, std::span<const bool>(tracked.get(), n), lopt, label_lag);
        silo::fill_skipped_poses(path, raw);
    };
    const bool relabel_batch = relabel && !online && oracle_path.empty(); // the oracle's labels are the truth's
    if (relabel_batch && !(calibrate && body_hits > 0)) relabel_raw(dims);
    const double t_chain = seconds_since(t0);
    // The performer's body, and every pose laid onto its mask with it.
    t0 = clock_type::now();
    // The body pass (docs/tracking-foreign.md): calibrate the performer's body on the frames the chain
    // matched best; chain again with every hit laid onto its mask with that body (the first pass's
    // hits, a second-order chain over the best --body-hits of them); calibrate again on that chain;
    // then lay every frame's pose onto its mask (silhouette_fit).  The start and the prior: where
    // capture skeletons put their joints (--landmarks mocap, the default), or the standard figure's
    // own template (--landmarks model: the convention of silo-render's truth).
    silo::body_proportions start_body = model_landmarks ? silo::standard_body_proportions() : silo::mocap_convention_proportions();
    fopt.calibration.fit.body_prior = silo::body_proportion_ranges(start_body);
    if (!body_path.empty())
        if (const auto r = silo::io::read_body_json(body_path, start_body); !r) return silo::cli::fail(tool, r.description());
    silo::body_dimensions body_dims = (calibrate || fit_frames || !body_path.empty()) ? silo::make_body_dimensions(start_body) : dims;
    silo::cli::fit_track_report fit_rep;
    if (online && ob.calibrated) {
        body_dims = ob.dims;
        fit_rep = online_fit_rep;
        fit_rep.seconds_frames = ob.seconds;
    }
    double t_rechain = 0;
    const bool second_pass = calibrate && body_hits > 0 && !online;
    if ((calibrate || fit_frames) && !online) {
        std::vector<std::uint8_t> fmask(npix);
        std::vector<float> zeta(n, 0.0f);
        for (std::size_t f = 0; f < n; ++f) zeta[f] = float(log[f].zeta);
        auto mask_of = [&](std::size_t f) -> silo::mask_view {
            decode_runs(kept_masks[f], fmask);
            return {fmask.data(), width, height};
        };
        silo::body_proportions bp = start_body;
        auto calibrate_on_chain = [&]() {
            fopt.calibrate = true;
            fopt.fit_frames = false;
            silo::cli::fit_track_report r;
            const bool ok = silo::cli::fit_track(raw, path, zeta, width, height, mask_of, fopt, bp, r);
            fit_rep.calibration = r.calibration;
            fit_rep.calibration_frames = r.calibration_frames;
            fit_rep.calibration_frame_list = r.calibration_frame_list;
            fit_rep.seconds_calibration += r.seconds_calibration;
            body_dims = silo::make_body_dimensions(bp);
            return ok;
        };
        if (calibrate && !calibrate_on_chain()) return silo::cli::fail(tool, "internal error: the calibration failed");
        if (second_pass) {
            const auto t1 = clock_type::now();
            silo::tracker_options topt2 = topt;
            topt2.second_order = true;
            auto trk2 = std::make_unique<tracker_t>();
            const std::size_t bytes2 = tracker_t::storage_bytes(width, height, lib.views().size(), window, topt2);
            std::unique_ptr<std::byte[]> storage2(new std::byte[bytes2]);
            if (trk2->init(lib, dims, width, height, window, {storage2.get(), bytes2}, topt2) != silo::tracker_status::ok)
                return silo::cli::fail(tool, "internal error: cannot start the second pass");
            trk2->use_body(body_dims, silo::body_shape::normal, {}, body_hits, body_placed);
            // The hits are the first pass's (the lookup does not depend on the body): only the
            // observation is made again, and every hit is laid onto it with the body.
            std::vector<std::byte> ows(silo::observe_workspace_bytes(width, height));
            auto obs = std::make_unique<silo::observed_silhouette>();
            std::vector<silo::lookup_hit> hits;
            for (std::size_t f = 0; f < n; ++f) {
                hits.clear();
                const std::uint32_t nc = log[f].report.candidates;
                for (std::uint32_t c = 0; c < nc; ++c) {
                    const silo::track_candidate& tc = trk->candidate(f, std::int32_t(c));
                    if (tc.jump) continue;
                    silo::lookup_hit h;
                    h.view = tc.view;
                    h.chamfer = tc.chamfer; // the second pass ranks them again by the library view's zeta
                    hits.push_back(h);
                }
                const silo::describe_status ds = nc ? silo::observe_silhouette(mask_of(f), ows, *obs) : silo::describe_status::empty;
                trk2->push_looked_up(ds, *obs, hits, log[f].report.examined);
            }
            if (trk2->decode(path) != n) return silo::cli::fail(tool, "internal error: decoding the second chain failed");
            raw.assign(n * d, 0.0);
            for (std::size_t f = 0; f < n; ++f) {
                if (path[f] == silo::viterbi_skipped) continue;
                const silo::pose_vector q = trk2->pose(f, path[f]);
                for (std::size_t j = 0; j < d; ++j) raw[f * d + j] = q[int(j)];
                log[f].zeta = trk2->candidate(f, path[f]).zeta;
                zeta[f] = float(log[f].zeta);
            }
            silo::fill_skipped_poses(path, raw);
            if (relabel_batch) relabel_raw(body_dims);
            trk = std::move(trk2);
            storage = std::move(storage2);
            t_rechain = seconds_since(t1);
            if (!calibrate_on_chain()) return silo::cli::fail(tool, "internal error: the calibration failed");
        }
        if (fit_frames) {
            fopt.calibrate = false;
            fopt.fit_frames = true;
            fopt.replace = !second_pass; // a body changed since the chain: start from its box placement
            silo::cli::fit_track_report r;
            if (!silo::cli::fit_track(raw, path, zeta, width, height, mask_of, fopt, bp, r))
                return silo::cli::fail(tool, "internal error: the fit failed");
            fit_rep.zeta_before = r.zeta_before;
            fit_rep.zeta_after = r.zeta_after;
            fit_rep.fitted_frames = r.fitted_frames;
            fit_rep.seconds_frames = r.seconds_frames;
        }
    }
    const double t_fit = seconds_since(t0);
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
        // The masks the tracker saw (kept run-length encoded), so video input refines as masks do.
        std::vector<std::uint8_t> rmask(npix);
        silo::cli::progress bar3("refining", n, quiet);
        auto mask_of = [&](std::size_t f) -> silo::mask_view {
            bar3.update(f + 1);
            if (path[f] == silo::viterbi_skipped) return {};
            decode_runs(kept_masks[f], rmask);
            return {rmask.data(), width, height};
        };
        smoothed = raw;
        if (!silo::cli::refine_track(body_dims, smoothed, n, width, height, mask_of, ropt, sopt, refine_rep))
            return silo::cli::fail(tool, "internal error: refinement failed");
        bar3.finish();
    }
    const double t_refine = seconds_since(t0);
    std::vector<silo::pose_vector> final_poses(n);
    for (std::size_t f = 0; f < n; ++f)
        for (std::size_t j = 0; j < d; ++j) final_poses[f][int(j)] = smoothed[f * d + j];
    const std::size_t printed_online = lines.emitted();
    if (online) lines.emit_rest(final_poses);
    online_file.reset();

    // Agreement of the fitted silhouette with the observed one (IoU), and the overlays: over the
    // input's own frames (read again) unless they are masks anyway or cannot be read twice.
    t0 = clock_type::now();
    std::filesystem::create_directories(out_dir, ec);
    if (ec) return silo::cli::fail(tool, "cannot create " + out_dir + ": " + ec.message());
    std::unique_ptr<silo::io::frame_source> again;
    if (overlays && kind != input_kind::masks && !overlay_on_mask) {
        if (src->can_rewind()) {
            if (const auto r = silo::io::open_frame_source(input, again, silo::cli::frame_source_options_for(seg_opt)); !r)
                return silo::cli::fail(tool, r.description());
            if (int rc = silo::cli::skip_frames(tool, *again, seg_opt.start)) return rc;
        } else {
            overlay_on_mask = true;
            if (!quiet) std::fprintf(stderr, "%s: note: %s can be read only once: the overlays are drawn over the masks\n", tool, input_name.c_str());
        }
    }
    if (kind == input_kind::masks) overlay_on_mask = true;
    std::vector<double> iou(n, 0.0);
    std::vector<bool> at_border(n, false); // the silhouette is cut by the image's edge (entering, leaving)
    // Frames the chain tracked: a skipped one (no usable silhouette) holds an interpolated pose for
    // the animation, but nothing was fitted there, so it is neither drawn nor scored.
    std::vector<std::uint8_t> tracked_flags(n);
    for (std::size_t f = 0; f < n; ++f) tracked_flags[f] = path[f] != silo::viterbi_skipped;
    std::vector<silo::io::image8> sheet;
    const std::size_t sheet_count = std::min<std::size_t>(n, 16);
    if (overlays) std::filesystem::create_directories(out / "overlays", ec);
    if (ec) return silo::cli::fail(tool, "cannot create " + (out / "overlays").string() + ": " + ec.message());
    if (save_fitted) std::filesystem::create_directories(out / "fitted", ec);
    if (ec) return silo::cli::fail(tool, "cannot create " + (out / "fitted").string() + ": " + ec.message());
    std::vector<std::uint8_t> fitted;
    silo::io::image8 img;
    silo::cli::progress bar2("overlays", n, quiet || !overlays);
    for (std::size_t f = 0; f < n; ++f) {
        decode_runs(kept_masks[f], mask);
        const bool frame_tracked = tracked_flags[f] != 0; // else IoU 0, out of the tracked frames' mean
        if (frame_tracked) silo::io::pose_silhouette_mask(body_dims, final_poses[f], width, height, fitted);
        else fitted.assign(std::size_t(width) * std::size_t(height), 0);
        std::size_t inter = 0, uni = 0;
        for (std::size_t i = 0; i < fitted.size(); ++i) {
            const bool a = mask[i] != 0, b = fitted[i] != 0;
            inter += a && b;
            uni += a || b;
        }
        iou[f] = frame_tracked && uni ? double(inter) / double(uni) : 0.0;
        for (int y = 0; y < height && !at_border[f]; ++y)
            at_border[f] = mask[std::size_t(y) * width] || mask[std::size_t(y) * width + width - 1];
        for (int x = 0; x < width && !at_border[f]; ++x)
            at_border[f] = mask[std::size_t(x)] || mask[std::size_t(height - 1) * width + x];
        if (save_fitted) {
            char name[40];
            std::snprintf(name, sizeof name, "fitted_%06lld.png", static_cast<long long>(log[f].number));
            if (!silo::io::encode_png(fitted.data(), width, height, 1, width, png) ||
                !silo::cli::write_file_atomic((out / "fitted" / name).string(), png, err))
                return silo::cli::fail(tool, err.empty() ? "cannot encode the fitted silhouette of frame " + std::to_string(f) : err);
        }
        if (!overlays) continue;
        img.width = width;
        img.height = height;
        if (overlay_on_mask) {
            img.channels = 1;
            img.pixels = mask;
        } else {
            bool got = false;
            if (const auto r = again->next(fr, got); !r) return silo::cli::fail(tool, r.description());
            if (!got || fr.width != width || fr.height != height)
                return silo::cli::fail(tool, input_name + " gave different frames on the second reading");
            img.channels = 3;
            img.pixels = fr.rgb;
        }
        silo::io::image8 ov;
        silo::io::overlay_style style;
        style.silhouette = style.skeleton = frame_tracked;
        if (!silo::io::render_pose_overlay(img, body_dims, final_poses[f], ov, err, style)) return silo::cli::fail(tool, err);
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

    // World placement (world_stage.hpp): on the floor, in metres, frames first..last tracked, feet locked.
    t0 = clock_type::now();
    silo::cli::world_stage_result world;
    {
        std::vector<std::uint8_t> cut_flags(n);
        std::vector<std::size_t> numbers(n);
        std::vector<Eigen::Vector2d> bottoms(n, Eigen::Vector2d::Constant(std::nan(""))); // observed lowest point
        for (std::size_t f = 0; f < n; ++f) {
            cut_flags[f] = at_border[f];
            numbers[f] = f;
            const silo::silhouette_frame& box = log[f].report.frame;
            if (tracked_flags[f] && box.height > 0) bottoms[f] = {box.centre_x, box.centre_y + 0.5 * box.height};
        }
        if (!silo::cli::world_stage(body_dims, final_poses, tracked_flags, cut_flags, bottoms, numbers, fps, wopt, world, err))
            return silo::cli::fail(tool, err);
        if (!silo::io::write_trajectory_csv((out / "trajectory.csv").string(), world.trajectory, err))
            return silo::cli::fail(tool, err);
    }
    const double t_world = seconds_since(t0);

    // Exports: glTF (binary, and text on request) and BVH of the body model.
    t0 = clock_type::now();
    silo::io::track_motion motion;
    motion.dimensions = world.body;
    motion.poses = world.poses;
    motion.root_positions = world.roots;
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
        po.title = "per-frame energy: " + std::filesystem::path(input_name).filename().string();
        if (!silo::io::write_plot_svg((out / "energy.svg").string(), series, err, po)) return silo::cli::fail(tool, err);
    }
    const double t_export = seconds_since(t0);

    // Outputs.
    std::string csv = pose_header();
    std::string pts = "{\"names\": [";
    for (std::size_t k = 0; k < silo::point_count; ++k) {
        if (k) pts += ", ";
        silo::cli::append_json_string(pts, silo::point_names[k]);
    }
    pts += "], \"units\": \"px\", \"source\": ";
    silo::cli::append_json_string(pts, std::filesystem::path(input_name).filename().string());
    pts += ", \"library\": ";
    silo::cli::append_json_string(pts, std::filesystem::path(lib_path).filename().string());
    pts += ",\n \"frames\": [\n";
    for (std::size_t f = 0; f < n; ++f) {
        const silo::pose_vector& q = final_poses[f];
        append_pose_row(csv, f, &smoothed[f * d]);
        silo::body_pose_frames fk;
        silo::forward_kinematics(body_dims, q, fk);
        const double s = q[silo::index(silo::pose_parameter::image_scale)];
        const double tx = q[silo::index(silo::pose_parameter::image_tx)], ty = q[silo::index(silo::pose_parameter::image_ty)];
        pts += f ? ",\n  {\"index\": " : "  {\"index\": ";
        pts += std::to_string(f) + ", \"number\": " + std::to_string(log[f].number);
        if (!log[f].file.empty()) {
            pts += ", \"file\": ";
            silo::cli::append_json_string(pts, std::filesystem::path(log[f].file).filename().string());
        }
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
    silo::cli::append_json_string(rep, input_name);
    rep += ", \"library\": ";
    silo::cli::append_json_string(rep, lib_path);
    rep += ", \"input_kind\": \"" + std::string(to_string(kind)) + "\", \"background\": \"" +
           (kind == input_kind::masks ? "none" : seg.mode_name()) + "\", \"overlay_on\": \"" +
           (!overlays ? "none" : overlay_on_mask ? "mask" : "frame") + "\"";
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
           std::to_string(ropt.search.max_evaluations) + ", \"restricted\": " + (topt.restricted.enabled ? "true" : "false") +
           ", \"full_scan_every\": " + std::to_string(topt.restricted.full_scan_every) +
           ", \"library_neighbours\": " + std::to_string(lib.neighbours().max_neighbours()) + ", \"fps\": ";
    silo::cli::append_double(rep, fps, 6);
    rep += std::string(", \"lookup_memory\": \"") + (topt.lookup.per_view ? "per-view" : "bounded") + "\"";
    rep += std::string(", \"online\": ") + (online ? "true" : "false");
    if (online) {
        rep += ", \"delay_seconds\": ";
        silo::cli::append_double(rep, delay_s, 6);
        rep += ", \"delay_frames\": " + std::to_string(delay_frames) +
               ", \"lines_printed_while_streaming\": " + std::to_string(printed_online);
    }
    rep += "}";
    if (refine) {
        rep += ",\n \"refinement\": {\"blocks\": " + std::to_string(refine_rep.blocks) +
               ", \"evaluations\": " + std::to_string(refine_rep.evaluations) + ", \"mean_zeta_before\": ";
        silo::cli::append_double(rep, refine_rep.before, 6);
        rep += ", \"mean_zeta_after\": ";
        silo::cli::append_double(rep, refine_rep.after, 6);
        rep += "}";
    }
    if (calibrate || fit_frames) {
        rep += ",\n \"fit\": {\"calibrated\": " + std::string(calibrate ? "true" : "false") +
               ", \"calibration_frames\": " + std::to_string(fit_rep.calibration_frames) +
               ", \"fitted_frames\": " + std::to_string(fit_rep.fitted_frames) + ", \"zeta_before\": ";
        silo::cli::append_double(rep, fit_rep.zeta_before, 6);
        rep += ", \"zeta_after\": ";
        silo::cli::append_double(rep, fit_rep.zeta_after, 6);
        rep += ", \"calibration_zeta_before\": ";
        silo::cli::append_double(rep, fit_rep.calibration.zeta_before, 6);
        rep += ", \"calibration_zeta_after\": ";
        silo::cli::append_double(rep, fit_rep.calibration.zeta_after, 6);
        rep += ", \"seconds_calibration\": ";
        silo::cli::append_double(rep, fit_rep.seconds_calibration, 6);
        rep += ", \"seconds_frames\": ";
        silo::cli::append_double(rep, fit_rep.seconds_frames, 6);
        rep += ", \"seconds_second_pass\": ";
        silo::cli::append_double(rep, t_rechain, 6);
        rep += ", \"second_pass_hits\": " + std::to_string(second_pass ? body_hits : 0) + "}";
    }
    if (online) {
        relabel_rep.swapped_legs = ft->exchanged_legs();
        relabel_rep.swapped_arms = ft->exchanged_arms();
    }
    const bool relabelled = relabel && (online || oracle_path.empty());
    rep += std::string(",\n \"labels\": {\"relabel\": ") + (relabelled ? "true" : "false") +
           ", \"strides\": " + (relabelled && lopt.strides ? "true" : "false") +
           ", \"lag_frames\": " + std::to_string(relabelled ? label_lag : 0) +
           ", \"legs_exchanged_frames\": " + std::to_string(relabel_rep.swapped_legs) +
           ", \"arms_exchanged_frames\": " + std::to_string(relabel_rep.swapped_arms) + "}";
    {
        const silo::body_proportions bp = silo::measure_proportions(body_dims);
        const auto a = bp.as_array();
        rep += ",\n \"body\": {";
        for (std::size_t i = 0; i < a.size(); ++i) {
            rep += i ? ", \"" : "\"";
            rep += std::string(silo::body_proportion_names[i]) + "\": ";
            silo::cli::append_double(rep, a[i], 6);
        }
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
    rep += ", \"fit\": ";
    silo::cli::append_double(rep, t_fit, 6);
    rep += ", \"world\": ";
    silo::cli::append_double(rep, t_world, 6);
    const double core = t_total_track + t_chain + t_fit + t_smooth + t_refine;
    rep += ", \"segment_decode\": ";
    silo::cli::append_double(rep, kind == input_kind::masks ? 0.0 : seg.timings().decode, 6);
    rep += ", \"segment\": ";
    silo::cli::append_double(rep, kind == input_kind::masks ? 0.0 : seg.timings().segment + seg.timings().model, 6);
    rep += "}, \"tracking_fps\": ";
    silo::cli::append_double(rep, core > 0 ? double(n) / core : 0.0, 6);
    rep += ", \"tracker_storage_bytes\": " + std::to_string(bytes);
    if (online) rep += ", \"frame_tracker_storage_bytes\": " + std::to_string(all_bytes);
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
    // Fitted-vs-observed IoU over the tracked frames (an untracked frame has nothing to compare), and
    // apart over those whose silhouette is clear of the image's edge and those it touches (entering,
    // leaving: a partial silhouette); "all_frames" counts untracked frames as 0, as mean_iou once did.
    silo::cli::iou_summary iou_sum;
    for (std::size_t f = 0; f < n; ++f) iou_sum.add(iou[f], tracked_flags[f] != 0, at_border[f]);
    const double mean_iou = iou_sum.tracked.mean();
    rep += "}, \"mean_iou\": ";
    silo::cli::append_double(rep, mean_iou, 6);
    rep += ", \"iou\": " + iou_sum.json();
    double examined = 0;
    for (const auto& l : log) examined += double(l.report.examined);
    rep += ", \"mean_examined_fraction\": ";
    silo::cli::append_double(rep, n && !lib.views().empty() ? examined / double(n) / double(lib.views().size()) : 0.0, 6);
    rep += ",\n " + silo::cli::world_report_json(world, wopt);
    rep += ",\n \"per_frame\": [\n";
    for (std::size_t f = 0; f < n; ++f) {
        const auto& l = log[f];
        rep += f ? ",\n  {\"index\": " : "  {\"index\": ";
        rep += std::to_string(f) + ", \"number\": " + std::to_string(l.number) + ", \"status\": \"" + (l.report.status == silo::tracker_status::ok ? "ok" : "skipped") + "\"";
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
        rep += std::string(", \"at_border\": ") + (at_border[f] ? "true" : "false");
        rep += std::string(", \"animated\": ") + ((world.flags[f] & silo::world_animated) ? "true" : "false") +
               ", \"contact\": [" + ((world.contacts[f] & 1) ? "true" : "false") + ", " +
               ((world.contacts[f] & 2) ? "true" : "false") + "], \"lowest_foot_m\": ";
        silo::cli::append_double(rep, world.lowest[f], 5);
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
                     "%s: %zu frames (%zu skipped) at %.1f frames/s (tracking only), %.2f s in all, mean IoU %.3f over the tracked frames, tracker storage %zu bytes\n"
                     "%s: wrote %s/ poses.csv points20.json report.json track.glb track.bvh trajectory.csv energy.svg%s\n"
                     "%s: view track.glb in any glTF viewer (e.g. Blender: File > Import > glTF 2.0)\n",
                     tool, n, skipped, core > 0 ? double(n) / core : 0.0, seconds_since(t_start), mean_iou, bytes, tool,
                     out_dir.c_str(), overlays ? " overlays.png overlays/" : "", tool);
    if (summary)
        std::fputs(silo::cli::world_summary_table(std::filesystem::path(input_name).filename().string(), n, n - skipped,
                                                  iou_sum, world).c_str(), stdout);
    return 0;
}
