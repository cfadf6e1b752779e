// silo-segment: silhouettes from real video.  Background model, graph-cut
// cleanup and the largest connected component (SiLo paper section 2.1); one
// 0/255 mask PNG per frame.
//
//   silo-segment INPUT -o DIR [--background auto|batch|online|plate:PATH] [options]
//
// INPUT is a folder or glob of images, a .y4m file ("-" for y4m on stdin) or
// a video file (decoded through ffmpeg).  See print_help() for the options.
#include "common/cli.hpp"
#include "common/cli_options.hpp"
#include "common/segmentation_pipeline.hpp"

#include "silo/io/image_io.hpp"

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

namespace {

constexpr const char* tool = "silo-segment";

void print_help() {
    std::printf(
        "silo-segment - person silhouettes from a fixed-camera video: one 0/255 mask PNG per frame\n"
        "\n"
        "Usage:\n"
        "  silo-segment INPUT -o DIR [options]\n"
        "\n"
        "INPUT:\n"
        "  a folder of PNG/JPEG frames, a quoted glob ('frames/*.jpg'), a .y4m file, '-' (y4m on stdin),\n"
        "  or a video file (any format ffmpeg reads; ffmpeg must be installed).\n"
        "  Masks are named after the input's frame numbers: in000123.jpg -> DIR/mask_000123.png;\n"
        "  video and y4m frames are numbered from 1.\n"
        "\n");
    std::fputs(silo::cli::segmentation_help(), stdout);
    std::printf(
        "\n"
        "Output:\n"
        "  -o, --output DIR       folder for the masks (created if missing)\n"
        "  --prefix P             mask file name prefix (default mask_)\n"
        "  --stats                print frame counts and timings (decode, model, segmentation, writing), and\n"
        "                         in how many frames the person selection split two people or joined pieces\n"
        "  --quiet                no progress bar, no notes\n"
        "  -h, --help             this text\n"
        "\n"
        "Examples:\n"
        "  silo-segment frames/ -o masks/\n"
        "  silo-segment 'frames/in*.jpg' -o masks/ --start 299 --frames 100\n"
        "  silo-segment walk.avi -o masks/ --background plate:empty-scene.avi\n"
        "  silo-segment walk.avi -o masks/ --plate-frames 50\n"
        "  ffmpeg -i walk.mp4 -f yuv4mpegpipe - | silo-segment - -o masks/ --background online\n");
}

struct args {
    std::string input, output, prefix = "mask_";
    bool stats = false, quiet = false;
    silo::cli::segmentation_options seg;
};

/// @return nothing to go on, or the exit code (the help or a usage error printed)
std::optional<int> parse_args(int argc, char** argv, args& a) {
    silo::cli::tool_app app;
    silo::cli::add_segmentation_options(app, a.seg);
    silo::cli::add_string(app, "-o,--output", a.output);
    silo::cli::add_value(app, "--prefix", [&a](const std::string& v) {
        if (v.find('/') != std::string::npos) throw silo::cli::usage_failure("--prefix must not contain '/'");
        a.prefix = v;
    });
    silo::cli::add_flag(app, "--stats", a.stats);
    silo::cli::add_flag(app, "-q,--quiet", a.quiet);
    std::vector<std::string> inputs;
    if (auto rc = silo::cli::parse(app, tool, argc, argv, print_help, &inputs)) return rc;
    if (inputs.size() > 1)
        return silo::cli::usage_error(tool, "more than one INPUT ('" + inputs[0] + "' and '" + inputs[1] + "')");
    if (inputs.empty()) return silo::cli::usage_error(tool, "missing INPUT (a folder, glob, .y4m, '-' or video file)");
    a.input = inputs[0];
    if (a.output.empty()) return silo::cli::usage_error(tool, "missing -o DIR (where the masks go)");
    if (int rc = silo::cli::finish_segmentation_options(tool, a.seg)) return rc;
    return std::nullopt;
}

std::string mask_name(const std::string& prefix, std::int64_t number) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%06lld", static_cast<long long>(number));
    std::string s = prefix;
    s += buf;
    s += ".png";
    return s;
}

int run(const args& a) {
    namespace fs = std::filesystem;
    silo::cli::segmentation_pipeline seg;
    if (int rc = seg.open(tool, a.input, a.seg, a.quiet)) return rc;
    const int w = seg.width(), h = seg.height();
    const std::size_t n = seg.pixels();
    std::error_code ec;
    fs::create_directories(a.output, ec);
    if (!fs::is_directory(a.output, ec)) return silo::cli::fail(tool, "cannot create the output folder " + a.output);

    const std::int64_t total = seg.expected_frames();
    silo::cli::progress bar("segment", total > 0 ? static_cast<std::size_t>(total) : 0, a.quiet);
    long long done = 0, empty = 0, full = 0, split_frames = 0, joined_frames = 0;
    std::int64_t first_full = -1;
    std::string png, err;
    std::vector<std::uint8_t> mask(n);
    silo::io::frame f;
    double t_write = 0;
    for (;;) {
        bool got = false;
        silo::foreground_result fr;
        if (int rc = seg.next(f, mask, got, fr)) return rc;
        if (!got) break;
        if (fr.empty) ++empty;
        if (seg.last_selection().splits > 0) ++split_frames;
        if (seg.last_selection().joined > 0) ++joined_frames;
        if (static_cast<double>(fr.area) >= 0.9 * static_cast<double>(n)) {
            if (full++ == 0) first_full = f.number;
        }
        const double t0 = silo::cli::thread_seconds();
        if (!silo::io::encode_png(mask.data(), w, h, 1, w, png))
            return silo::cli::fail(tool, "cannot encode the mask of frame " + std::to_string(f.number));
        const std::string out = (fs::path(a.output) / mask_name(a.prefix, f.number)).string();
        if (!silo::cli::write_file_atomic(out, png, err)) return silo::cli::fail(tool, err);
        t_write += silo::cli::thread_seconds() - t0;
        ++done;
        bar.update(static_cast<std::size_t>(done));
    }
    bar.finish();
    const std::string& input_name = seg.input_name();
    if (done == 0) return silo::cli::fail(tool, input_name + ": no frames to segment" + (a.seg.start > 0 ? " after --start" : ""));
    const bool plus_online = seg.learns_online() && seg.mode() != silo::cli::background_mode::online;
    if (!a.quiet)
        std::fprintf(stderr, "%s: wrote %lld masks to %s (%lld empty frames); background %s%s\n", tool, done,
                     a.output.c_str(), empty, seg.mode_name(), plus_online ? " + online" : "");
    if (full > 0)
        std::fprintf(stderr,
                     "%s: warning: %lld frames are over 90%% foreground, the first is frame %lld of %s "
                     "(did the light change or the camera move?)\n",
                     tool, full, static_cast<long long>(first_full), input_name.c_str());
    if (a.stats) {
        const silo::cli::segmentation_timings& t = seg.timings();
        const double seg_fps = t.segment > 0 ? double(done) / t.segment : 0;
        const double model_fps = (t.segment + t.model) > 0 ? double(done) / (t.segment + t.model) : 0;
        std::fprintf(stderr,
                     "%s: stats: frames=%lld empty=%lld width=%d height=%d mode=%s decode_s=%.4f model_s=%.4f "
                     "segment_s=%.4f write_s=%.4f segment_fps=%.1f segment_with_model_fps=%.1f split_frames=%lld "
                     "joined_frames=%lld\n",
                     tool, done, empty, w, h, seg.mode_name(), t.decode, t.model, t.segment, t_write, seg_fps, model_fps,
                     split_frames, joined_frames);
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        print_help();
        return 2;
    }
    args a;
    if (auto rc = parse_args(argc, argv, a)) return *rc;
    return run(a);
}
