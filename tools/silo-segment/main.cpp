// silo-segment: silhouettes from real video.  Background model, graph-cut
// cleanup and the largest connected component (SiLo paper section 2.1); one
// 0/255 mask PNG per frame.
//
//   silo-segment INPUT -o DIR [--background auto|batch|online|plate:PATH] [options]
//
// INPUT is a folder or glob of images, a .y4m file ("-" for y4m on stdin) or
// a video file (decoded through ffmpeg).  See print_help() for the options.
#include "common/cli.hpp"

#include "silo/io/frame_source.hpp"
#include "silo/io/image_io.hpp"
#include "silo/segment/background_model.hpp"
#include "silo/segment/foreground.hpp"
#include "silo/segment/online_background.hpp"

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include <time.h>

namespace {

constexpr const char* tool = "silo-segment";

// Frames over 16 Mpixel are refused: the segmentation keeps about 100 bytes a pixel
// (foreground workspace, background model, batch samples), so this bounds the memory a
// declared frame size can ask for at under 2 GB.  4K UHD (8.3 Mpixel) is well inside.
constexpr std::size_t max_frame_pixels = std::size_t{1} << 24;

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
        "\n"
        "Background model:\n"
        "  --background auto      batch for files and folders, online for stdin (default)\n"
        "  --background batch     robust per-pixel mean and spread over the whole clip, outliers excluded,\n"
        "                         repaired where someone stood still (reads the input twice; keeps up to\n"
        "                         --samples frames in memory and says how much)\n"
        "  --background online    learns while streaming; foreground is never learnt, so a person\n"
        "                         standing still stays foreground\n"
        "  --background plate:PATH  an empty-scene clip (any INPUT form) is the background, then online\n"
        "  --plate-frames N       the first N frames of INPUT show the empty scene: they are the plate\n"
        "  --adapt | --no-adapt   keep learning online after a batch or plate estimate\n"
        "                         (default: plates adapt, batch does not)\n"
        "  --samples K            frames the batch/plate estimate keeps, 2..64 (default 64, or fewer\n"
        "                         for frames so large that 64 would take over 512 MB)\n"
        "  --learning-rate A      online learning rate per frame (default 0.01)\n"
        "  --noise-floor L[,C]    smallest spread trusted, grey levels, luma and chroma (default 4,2)\n"
        "\n"
        "Foreground:\n"
        "  --threshold T          deviation from the background, in spreads, where a pixel is undecided (default 6)\n"
        "  --chroma-weight W      weight of colour against brightness in the deviation (default 1)\n"
        "  --smoothness S         graph-cut neighbour weight (default 1); 0 = plain threshold, no graph cut\n"
        "  --shadows              count shadow-like pixels (darker, same colour) as background\n"
        "  --keep largest|all     the largest component (default: one person) or every component\n"
        "  --min-area N[%%]        smallest silhouette, pixels or percent of the frame (default 0.1%%);\n"
        "                         frames with nothing that large get an empty mask\n"
        "  (a frame that is nearly all foreground - the light changed, the camera moved - keeps its\n"
        "  mask; the summary counts such frames and names the first one)\n"
        "\n"
        "Frames and output:\n"
        "  -o, --output DIR       folder for the masks (created if missing)\n"
        "  --start N              skip the first N frames of INPUT\n"
        "  --frames N             process at most N frames\n"
        "  --prefix P             mask file name prefix (default mask_)\n"
        "  --ffmpeg PATH          the ffmpeg to use (default: ffmpeg on PATH, or $SILO_FFMPEG)\n"
        "  (frames over 16 Mpixel are refused: scale such video down first)\n"
        "  --stats                print frame counts and timings (decode, model, segmentation, writing)\n"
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

enum class bg_mode { auto_, batch, online, plate_file, plate_frames };

struct args {
    std::string input, output, plate, prefix = "mask_", ffmpeg;
    bg_mode mode = bg_mode::auto_;
    long long plate_frames = 0;
    int adapt = -1; // -1 default, 0 no, 1 yes
    int samples = 64;
    bool samples_given = false;
    long long start = 0, frames = -1;
    bool stats = false, quiet = false;
    float min_area_pct = -1;
    silo::foreground_options fg{};
    silo::batch_background_options batch{};
    silo::online_background_options online{};
};

bool parse_float(const std::string& s, float& out) {
    if (s.empty()) return false;
    const char* b = s.data();
    const char* e = b + s.size();
    auto [p, ec] = std::from_chars(b, e, out);
    return ec == std::errc() && p == e && std::isfinite(out);
}
bool parse_ll(const std::string& s, long long& out) {
    if (s.empty()) return false;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && p == s.data() + s.size();
}

int parse_args(int argc, char** argv, args& a) {
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        auto value = [&](std::string& v) -> bool {
            if (i + 1 >= argc) return false;
            v = argv[++i];
            return true;
        };
        std::string v;
        auto need = [&]() -> int { return silo::cli::usage_error(tool, "option " + s + " needs a value"); };
        auto bad = [&](const char* what) -> int {
            return silo::cli::usage_error(tool, "option " + s + ": '" + v + "' is not " + what);
        };
        if (s == "-o" || s == "--output") {
            if (!value(a.output)) return need();
        } else if (s == "--background") {
            if (!value(v)) return need();
            if (v == "auto")
                a.mode = bg_mode::auto_;
            else if (v == "batch")
                a.mode = bg_mode::batch;
            else if (v == "online")
                a.mode = bg_mode::online;
            else if (v.rfind("plate:", 0) == 0 && v.size() > 6) {
                a.mode = bg_mode::plate_file;
                a.plate = v.substr(6);
            } else
                return bad("auto, batch, online or plate:PATH");
        } else if (s == "--plate-frames") {
            if (!value(v)) return need();
            if (!parse_ll(v, a.plate_frames) || a.plate_frames < 1) return bad("a positive frame count");
        } else if (s == "--adapt") {
            a.adapt = 1;
        } else if (s == "--no-adapt") {
            a.adapt = 0;
        } else if (s == "--samples") {
            long long k = 0;
            if (!value(v)) return need();
            if (!parse_ll(v, k) || k < 2 || k > silo::batch_background::max_samples_limit) return bad("a count 2..64");
            a.samples = static_cast<int>(k);
            a.samples_given = true;
        } else if (s == "--learning-rate") {
            if (!value(v)) return need();
            if (!parse_float(v, a.online.learning_rate) || a.online.learning_rate <= 0 || a.online.learning_rate > 1)
                return bad("a rate in (0, 1]");
        } else if (s == "--noise-floor") {
            if (!value(v)) return need();
            const std::size_t comma = v.find(',');
            float l = 0, c = 0;
            if (!parse_float(v.substr(0, comma), l) || l <= 0) return bad("L or L,C with positive grey levels");
            c = l / 2;
            if (comma != std::string::npos && (!parse_float(v.substr(comma + 1), c) || c <= 0))
                return bad("L or L,C with positive grey levels");
            a.batch.floor = a.online.floor = silo::spread_floor{l, c};
        } else if (s == "--threshold") {
            if (!value(v)) return need();
            if (!parse_float(v, a.fg.threshold) || a.fg.threshold <= 0) return bad("a positive number");
            a.batch.ghost_threshold = a.fg.threshold;
        } else if (s == "--chroma-weight") {
            if (!value(v)) return need();
            if (!parse_float(v, a.fg.chroma_weight) || a.fg.chroma_weight < 0) return bad("a number >= 0");
            a.batch.chroma_weight = a.fg.chroma_weight;
        } else if (s == "--smoothness") {
            if (!value(v)) return need();
            if (!parse_float(v, a.fg.smoothness) || a.fg.smoothness < 0) return bad("a number >= 0");
        } else if (s == "--shadows") {
            a.fg.shadows = true;
        } else if (s == "--keep") {
            if (!value(v)) return need();
            if (v == "largest")
                a.fg.keep = silo::keep_mode::largest;
            else if (v == "all")
                a.fg.keep = silo::keep_mode::all;
            else
                return bad("largest or all");
        } else if (s == "--min-area") {
            if (!value(v)) return need();
            if (!v.empty() && v.back() == '%') {
                if (!parse_float(v.substr(0, v.size() - 1), a.min_area_pct) || a.min_area_pct < 0 || a.min_area_pct > 100)
                    return bad("a pixel count or a percentage");
            } else {
                long long n = 0;
                if (!parse_ll(v, n) || n < 1 || n > 1000000000) return bad("a pixel count or a percentage");
                a.fg.min_area = static_cast<int>(n);
            }
        } else if (s == "--start") {
            if (!value(v)) return need();
            if (!parse_ll(v, a.start) || a.start < 0) return bad("a frame count >= 0");
        } else if (s == "--frames") {
            if (!value(v)) return need();
            if (!parse_ll(v, a.frames) || a.frames < 1) return bad("a positive frame count");
        } else if (s == "--prefix") {
            if (!value(a.prefix)) return need();
            if (a.prefix.find('/') != std::string::npos) return silo::cli::usage_error(tool, "--prefix must not contain '/'");
        } else if (s == "--ffmpeg") {
            if (!value(a.ffmpeg)) return need();
        } else if (s == "--stats") {
            a.stats = true;
        } else if (s == "-q" || s == "--quiet") {
            a.quiet = true;
        } else if (s != "-" && !s.empty() && s[0] == '-') {
            return silo::cli::usage_error(tool, "unknown option '" + s + "'");
        } else if (a.input.empty()) {
            a.input = s;
        } else {
            return silo::cli::usage_error(tool, "more than one INPUT ('" + a.input + "' and '" + s + "')");
        }
    }
    if (a.input.empty()) return silo::cli::usage_error(tool, "missing INPUT (a folder, glob, .y4m, '-' or video file)");
    if (a.output.empty()) return silo::cli::usage_error(tool, "missing -o DIR (where the masks go)");
    if (a.plate_frames > 0) {
        if (a.mode != bg_mode::auto_)
            return silo::cli::usage_error(tool, "--plate-frames cannot be combined with --background");
        a.mode = bg_mode::plate_frames;
    }
    if (a.ffmpeg.empty()) {
        const char* env = std::getenv("SILO_FFMPEG");
        a.ffmpeg = env && *env ? env : "ffmpeg";
    }
    return 0;
}

// Timings are CPU time of this thread, so they mean "on one core" even on a loaded machine.
struct clock_type {
    using time_point = double;
    static double now() {
        timespec ts{};
        ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
        return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    }
};
double seconds_since(double t0) { return clock_type::now() - t0; }

struct timings {
    double decode = 0, model = 0, segment = 0, write = 0;
};

silo::rgb_view view_of(const silo::io::frame& f) {
    return {reinterpret_cast<const silo::rgb8*>(f.rgb.data()), f.width, f.height};
}

std::string mask_name(const std::string& prefix, std::int64_t number) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%06lld", static_cast<long long>(number));
    std::string s = prefix;
    s += buf;
    s += ".png";
    return s;
}

std::string megabytes(std::size_t bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f MB", static_cast<double>(bytes) / 1e6);
    return buf;
}

// Feed frames of `src` (at most `limit`, all when < 0) to the batch estimator; `read` counts them.
// When the number of frames is known (`expected` >= 0), frames between samples are skipped, not decoded.
int sample_frames(silo::io::frame_source& src, long long limit, long long expected, silo::batch_background& bb,
                  silo::io::frame& f, timings& t, long long& read, const std::string& label, bool quiet) {
    read = 0;
    if (expected >= 0) bb.expect_frames(static_cast<long>(expected));
    silo::cli::progress bar(label, expected > 0 ? static_cast<std::size_t>(expected) : 0, quiet);
    for (;;) {
        if (limit >= 0 && read >= limit) break;
        auto t0 = clock_type::now();
        if (!bb.wants_next()) {
            std::int64_t skipped = 0;
            silo::io::parse_result r = src.skip(1, skipped);
            t.decode += seconds_since(t0);
            if (!r) return silo::cli::fail(tool, r.description());
            if (skipped == 0) break;
            bb.pass();
            ++read;
            bar.update(static_cast<std::size_t>(read));
            continue;
        }
        bool got = false;
        silo::io::parse_result r = src.next(f, got);
        t.decode += seconds_since(t0);
        if (!r) return silo::cli::fail(tool, r.description());
        if (!got) break;
        if (f.width != bb.width() || f.height != bb.height())
            return silo::cli::fail(tool, "frame " + std::to_string(f.number) + " is " + std::to_string(f.width) + " x " +
                                             std::to_string(f.height) + ", expected " + std::to_string(bb.width()) +
                                             " x " + std::to_string(bb.height()));
        t0 = clock_type::now();
        bb.add(view_of(f));
        t.model += seconds_since(t0);
        ++read;
        bar.update(static_cast<std::size_t>(read));
    }
    bar.finish();
    return 0;
}

int skip_start(silo::io::frame_source& src, long long start) {
    if (start <= 0) return 0;
    std::int64_t skipped = 0;
    silo::io::parse_result r = src.skip(start, skipped);
    if (!r) return silo::cli::fail(tool, r.description());
    return 0;
}

int run(const args& a) {
    namespace fs = std::filesystem;
    silo::io::frame_source_options so;
    so.ffmpeg = a.ffmpeg;
    so.image.max_pixels = max_frame_pixels;
    std::unique_ptr<silo::io::frame_source> src;
    silo::io::parse_result r = silo::io::open_frame_source(a.input, src, so);
    if (!r) return silo::cli::fail(tool, r.description());
    const int w = src->width(), h = src->height();
    const std::string input_name = a.input == "-" ? std::string("<stdin>") : a.input;
    if (w <= 0 || h <= 0) return silo::cli::fail(tool, input_name + ": the input has no frame size");
    if (silo::foreground_workspace::required_bytes(w, h) == 0 ||
        static_cast<std::size_t>(w) * static_cast<std::size_t>(h) > max_frame_pixels)
        return silo::cli::fail(tool, input_name + ": frames of " + std::to_string(w) + " x " + std::to_string(h) +
                                         " are too large (limit 16 Mpixel)",
                               "scale the video down first, e.g. ffmpeg -i IN -vf scale=1920:-2 OUT");
    // The frame size comes from a header (y4m, image): decode the first frame before
    // allocating anything sized by it, so a short file declaring a huge frame fails here.
    if (src->can_rewind()) {
        silo::io::frame probe;
        bool got = false;
        r = src->next(probe, got);
        if (!r) return silo::cli::fail(tool, r.description());
        if (!got) return silo::cli::fail(tool, input_name + ": no frames to segment");
        r = src->rewind();
        if (!r) return silo::cli::fail(tool, r.description());
    }

    std::error_code ec;
    fs::create_directories(a.output, ec);
    if (!fs::is_directory(a.output, ec)) return silo::cli::fail(tool, "cannot create the output folder " + a.output);

    bg_mode mode = a.mode;
    if (mode == bg_mode::auto_) mode = src->can_rewind() ? bg_mode::batch : bg_mode::online;
    if ((mode == bg_mode::batch || mode == bg_mode::plate_frames) && !src->can_rewind())
        return silo::cli::fail(tool, std::string(mode == bg_mode::batch ? "--background batch" : "--plate-frames") +
                                         " reads the input twice, and " + src->description() + " can be read only once",
                               "use --background online or --background plate:PATH");
    const bool adapt = a.adapt >= 0 ? a.adapt == 1 : (mode == bg_mode::plate_file || mode == bg_mode::plate_frames);
    const bool online = mode == bg_mode::online || adapt;

    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    std::vector<silo::background_pixel> model(n);
    const silo::mutable_background_view model_view(model.data(), w, h);
    timings t;
    silo::io::frame f;
    long long batch_frames = 0;
    silo::batch_estimate_result est;

    const char* mode_name = mode == bg_mode::batch          ? "batch"
                            : mode == bg_mode::online       ? "online"
                            : mode == bg_mode::plate_file   ? "plate"
                                                            : "plate-frames";
    if (mode != bg_mode::online) {
        std::unique_ptr<silo::io::frame_source> plate_src;
        silo::io::frame_source* from = src.get();
        long long limit = -1;
        if (mode == bg_mode::plate_file) {
            r = silo::io::open_frame_source(a.plate, plate_src, so);
            if (!r) return silo::cli::fail(tool, "background plate: " + r.description());
            if (plate_src->width() != w || plate_src->height() != h)
                return silo::cli::fail(tool, "background plate " + a.plate + " is " + std::to_string(plate_src->width()) +
                                                 " x " + std::to_string(plate_src->height()) + " but " + a.input +
                                                 " is " + std::to_string(w) + " x " + std::to_string(h));
            from = plate_src.get();
        } else {
            if (int rc = skip_start(*src, a.start)) return rc;
            limit = mode == bg_mode::plate_frames ? a.plate_frames : a.frames;
        }
        // Unless --samples says otherwise, large frames keep fewer samples, to stay under 512 MB.
        int samples = a.samples;
        constexpr std::size_t budget = std::size_t{512} << 20;
        while (!a.samples_given && samples > 8 && silo::batch_background::required_bytes(w, h, samples) > budget)
            samples -= 2;
        const std::size_t bytes = silo::batch_background::required_bytes(w, h, samples);
        std::vector<std::byte> mem(bytes);
        silo::batch_background bb(mem, w, h, samples);
        if (!a.quiet)
            std::fprintf(stderr, "%s: %s background: keeping up to %d sampled frames in memory (%s)\n", tool, mode_name,
                         bb.capacity(), megabytes(bytes).c_str());
        long long expected = from->frame_count();
        if (expected >= 0 && from == src.get()) expected = std::max(0LL, expected - a.start);
        if (limit >= 0 && (expected < 0 || expected > limit)) expected = limit;
        if (from->frame_count() < 0) expected = -1; // unknown length (video): decode every frame
        if (int rc = sample_frames(*from, limit, expected, bb, f, t, batch_frames,
                                   mode == bg_mode::plate_file ? "plate" : "background", a.quiet))
            return rc;
        if (batch_frames == 0)
            return silo::cli::fail(tool, (mode == bg_mode::plate_file ? a.plate : a.input) + ": no frames to build the background from");
        const auto t0 = clock_type::now();
        est = bb.estimate(model_view, a.batch);
        t.model += seconds_since(t0);
        if (!est) return silo::cli::fail(tool, std::string("background estimate failed: ") + silo::to_string(est.status));
        if (!a.quiet)
            std::fprintf(stderr, "%s: background from %d of %lld frames; %d ghost blobs repaired (%d pixels)\n", tool,
                         est.samples, batch_frames, est.ghosts, est.repaired_pixels);
        if (mode != bg_mode::plate_file) {
            r = src->rewind();
            if (!r) return silo::cli::fail(tool, r.description());
        }
    }
    if (int rc = skip_start(*src, a.start)) return rc;

    silo::foreground_options fo = a.fg;
    if (a.min_area_pct >= 0) {
        fo.min_area = 0;
        fo.min_area_fraction = a.min_area_pct / 100.0f;
    }
    std::vector<std::byte> fg_mem(silo::foreground_workspace::required_bytes(w, h));
    silo::foreground_workspace ws(fg_mem, w, h);
    std::vector<std::uint16_t> counters(a.online.absorb_frames > 0 ? n : 0);
    silo::online_background ob(model_view, a.online, counters);
    if (mode != bg_mode::online) ob.adopt();
    std::vector<std::uint8_t> mask(n);
    std::vector<silo::ycc8> scratch(n);

    std::int64_t total = batch_frames > 0 && mode == bg_mode::batch ? batch_frames : src->frame_count();
    if (total >= 0 && mode != bg_mode::batch) total = std::max<std::int64_t>(0, total - a.start);
    if (a.frames > 0 && (total < 0 || total > a.frames)) total = a.frames;
    silo::cli::progress bar("segment", total > 0 ? static_cast<std::size_t>(total) : 0, a.quiet);
    long long done = 0, empty = 0, full = 0;
    std::int64_t first_full = -1;
    std::string png, err;
    bool first = true;
    for (;;) {
        if (a.frames > 0 && done >= a.frames) break;
        auto t0 = clock_type::now();
        bool got = false;
        r = src->next(f, got);
        t.decode += seconds_since(t0);
        if (!r) return silo::cli::fail(tool, r.description());
        if (!got) break;
        if (f.width != w || f.height != h)
            return silo::cli::fail(tool, "frame " + std::to_string(f.number) + " is " + std::to_string(f.width) + " x " +
                                             std::to_string(f.height) + ", expected " + std::to_string(w) + " x " +
                                             std::to_string(h));
        t0 = clock_type::now();
        if (first && mode == bg_mode::online) ob.start(view_of(f), silo::mutable_ycc_view(scratch.data(), w, h));
        first = false;
        const silo::foreground_result fr =
            silo::segment_foreground(view_of(f), model_view, ws, silo::mutable_mask_view(mask.data(), w, h), fo);
        if (!fr) return silo::cli::fail(tool, std::string("segmentation failed: ") + silo::to_string(fr.status));
        if (online) ob.update(ws);
        t.segment += seconds_since(t0);
        if (fr.empty) ++empty;
        if (static_cast<double>(fr.area) >= 0.9 * static_cast<double>(n)) {
            if (full++ == 0) first_full = f.number;
        }
        t0 = clock_type::now();
        if (!silo::io::encode_png(mask.data(), w, h, 1, w, png))
            return silo::cli::fail(tool, "cannot encode the mask of frame " + std::to_string(f.number));
        const std::string out = (fs::path(a.output) / mask_name(a.prefix, f.number)).string();
        if (!silo::cli::write_file_atomic(out, png, err)) return silo::cli::fail(tool, err);
        t.write += seconds_since(t0);
        ++done;
        bar.update(static_cast<std::size_t>(done));
    }
    bar.finish();
    if (done == 0) return silo::cli::fail(tool, input_name + ": no frames to segment" + (a.start > 0 ? " after --start" : ""));
    if (!a.quiet)
        std::fprintf(stderr, "%s: wrote %lld masks to %s (%lld empty frames); background %s%s\n", tool, done,
                     a.output.c_str(), empty, mode_name, online && mode != bg_mode::online ? " + online" : "");
    if (full > 0)
        std::fprintf(stderr,
                     "%s: warning: %lld frames are over 90%% foreground, the first is frame %lld of %s "
                     "(did the light change or the camera move?)\n",
                     tool, full, static_cast<long long>(first_full), input_name.c_str());
    if (a.stats) {
        const double seg_fps = t.segment > 0 ? double(done) / t.segment : 0;
        const double model_fps = (t.segment + t.model) > 0 ? double(done) / (t.segment + t.model) : 0;
        std::fprintf(stderr,
                     "%s: stats: frames=%lld empty=%lld width=%d height=%d mode=%s decode_s=%.4f model_s=%.4f "
                     "segment_s=%.4f write_s=%.4f segment_fps=%.1f segment_with_model_fps=%.1f\n",
                     tool, done, empty, w, h, mode_name, t.decode, t.model, t.segment, t.write, seg_fps, model_fps);
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    for (int i = 1; i < argc; ++i)
        if (!std::strcmp(argv[i], "-h") || !std::strcmp(argv[i], "--help")) {
            print_help();
            return 0;
        }
    if (argc < 2) {
        print_help();
        return 2;
    }
    args a;
    if (int rc = parse_args(argc, argv, a)) return rc;
    return run(a);
}
