// silo-stream (examples/stream-y4m): the small Linux example of silo::frame_tracker - y4m video on
// stdin, each pose on stdout once it is final.  Everything per frame happens inside the one
// object (include/silo/track/frame_tracker.hpp): online background model, foreground by graph
// cut, largest component, lookup, chain, commit after the delay, the body pass (the body
// calibrated on the first 2 s, every pose fitted to its mask), labels, smoothing; this file only
// reads frames and prints.  Its defaults are silo-track --online's: the same lines.
//
//   ffmpeg -i walk.mp4 -f yuv4mpegpipe - | silo-stream -l LIB.silo [--delay S] [--first-order] [--hits K]
//
// Output: silo-track --online's line (frame + the 38 parameters, its poses.csv columns, the same
// bytes), then "tracked" and the 20 points of interest x y depth in pixels; one line per frame, in
// order, a delay after it arrived.  Memory: frame_tracker::storage_bytes, allocated once before
// the first frame.
// A bad frame (cut short, a header that is not FRAME, a second stream header: another frame
// size) ends the stream there: the frames before it are finished and printed as at a clean end,
// then the error (frame number and byte offset) goes to stderr and the exit status is 1.
// Every line is flushed as it is printed (tests/tools/silo_stream_soak_test.cpp).
#include "common/cli.hpp"
#include "common/cli_options.hpp"

#include "silo/body/pose_parameters.hpp"
#include "silo/io/frame_source.hpp"
#include "silo/io/silo_file_writer.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/track/frame_tracker.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr const char* tool = "silo-stream";

void print_help() {
    std::printf(
        "silo-stream - track a y4m stream from stdin with silo::frame_tracker, printing each pose once final\n\n"
        "Usage:\n  silo-stream -l LIB.silo [options] < video.y4m\n\n"
        "Options:\n"
        "  -l, --library LIB   the silhouette library (silo-pack; required)\n"
        "  --delay SECONDS     commit delay (default 0.5; frames = SECONDS x the stream's frame rate)\n"
        "  --hits K            library hits per frame (default 30)\n"
        "  --first-order       chain without the change of velocity (default: second order)\n"
        "  --second-order      chain with the change of velocity too (the default)\n"
        "  --calibration-seconds S  the body is calibrated on the first S seconds (default 2)\n"
        "  --no-rechain        fit the held frames as first chained (default: chain them again with the body)\n"
        "  --no-body           no body pass: the standard figure, poses as chained (about 9 MB less)\n"
        "  --no-smooth         print the committed poses without spline smoothing\n"
        "  --storage           print the bytes frame_tracker needs for this stream and exit\n\n"
        "Output: per frame one line: frame, the 38 pose parameters (silo-track --online's line, the\n"
        "same bytes with the same options), tracked (0/1), then the 20 points of interest as x y\n"
        "depth in image pixels.  The first lines wait until the body is calibrated (2 s of committed\n"
        "frames).  Lines come --delay after their frame, plus the 8 frames after which the legs' and arms' labels are decided\n"
        "(include/silo/track/limb_labels.hpp), plus 11-16 frames with smoothing; the last ones at the end.\n"
        "Frames are numbered from 0.  A bad frame (truncated, no FRAME header, a new stream header)\n"
        "ends the stream: the lines of every frame before it are printed, then the error goes to\n"
        "stderr (1-based frame number, byte offset) and the exit status is 1.\n\n"
        "Examples:\n"
        "  ffmpeg -i walk.mp4 -f yuv4mpegpipe - | silo-stream -l default.silo > poses.txt\n"
        "  silo-stream -l default.silo --first-order --hits 50 --no-body < walk.y4m\n");
}

} // namespace

int main(int argc, char** argv) {
    std::string lib_path;
    silo::frame_tracker_options fo;
    double delay_s = 0.5;
    bool storage_only = false;
    namespace cl = silo::cli;
    cl::tool_app app;
    cl::add_string(app, "-l,--library", lib_path, "-l needs LIB.silo");
    cl::add_number(app, "--delay", delay_s, 0, 60, "--delay needs seconds (0..60)");
    std::size_t hits = 0; // 0: frame_tracker's default
    cl::add_number(app, "--hits", hits, 1, 64, "--hits needs 1..64");
    cl::add_flag(app, "--second-order", fo.track.second_order);
    cl::add_flag(app, "--first-order", fo.track.second_order, false);
    bool no_body = false;
    double calibration_s = 2.0;
    cl::add_number(app, "--calibration-seconds", calibration_s, 0, 3600, "--calibration-seconds needs seconds >= 0");
    cl::add_flag(app, "--no-body", no_body);
    cl::add_flag(app, "--no-rechain", fo.body.rechain, false);
    cl::add_flag(app, "--no-smooth", fo.smooth, false);
    cl::add_flag(app, "--storage", storage_only);
    if (auto rc = cl::parse(app, tool, argc, argv, print_help, nullptr, "unknown argument")) return *rc;
    if (hits > 0) fo.track.lookup.hits = fo.track.lookup.min_hits = hits;
    if (lib_path.empty()) return silo::cli::usage_error(tool, "missing -l LIB.silo");

    silo::io::mapped_file mf;
    std::string err;
    if (!mf.open(lib_path, err)) return silo::cli::fail(tool, err);
    silo::silo_file_view file;
    silo::pose_library_view lib;
    if (const silo::silo_file_error e = silo::silo_file_view::open(mf.data(), mf.size(), file))
        return silo::cli::fail(tool, silo::io::describe(e, lib_path));
    if (const silo::library_error e = silo::pose_library_view::open(file, lib)) return silo::cli::fail(tool, silo::io::describe(e, lib_path));

    std::unique_ptr<silo::io::frame_source> src;
    if (const auto r = silo::io::open_frame_source("-", src, {}); !r) return silo::cli::fail(tool, r.description());
    const int w = src->width(), h = src->height();
    const double fps = src->fps() > 0 ? src->fps() : 30;
    fo.delay_frames = std::size_t(std::lround(delay_s * fps));
    // The body is calibrated on the first seconds (as silo-track --online: at least 12 frames).
    fo.body.calibration_window = std::max<std::size_t>(12, std::size_t(std::lround(calibration_s * fps)));
    if (no_body) fo.body.calibrate = fo.body.fit_frames = false;
    using tracker_t = silo::frame_tracker<128>;
    const std::size_t bytes = tracker_t::storage_bytes(w, h, lib.views().size(), fo);
    if (storage_only) {
        std::printf("%zu bytes for %dx%d frames (%zu of them the tracker's)\n", bytes, w, h,
                    tracker_t::tracker_storage(w, h, lib.views().size(), fo));
        return 0;
    }
    std::vector<std::byte> storage(bytes);
    auto trk = std::make_unique<tracker_t>();
    if (const auto s = trk->init(lib, silo::standard_body_dimensions(), w, h, storage, fo); s != silo::frame_tracker_status::ok)
        return silo::cli::fail(tool, silo::to_string(s));

    std::string line;
    auto print = [&](const silo::committed_pose& p) {
        char buf[48];
        line = std::to_string(p.frame);
        for (std::size_t j = 0; j < silo::pose_parameter_count; ++j) {
            std::snprintf(buf, sizeof buf, ",%.9g", p.pose[int(j)]);
            line += buf;
        }
        line += p.tracked ? ",1" : ",0";
        for (const auto& pt : p.points) {
            std::snprintf(buf, sizeof buf, ",%.3f,%.3f,%.3f", double(pt[0]), double(pt[1]), double(pt[2]));
            line += buf;
        }
        line += '\n';
        const bool ok = std::fwrite(line.data(), 1, line.size(), stdout) == line.size();
        return std::fflush(stdout) == 0 && ok;
    };
    silo::io::frame fr;
    silo::committed_pose p;
    std::size_t frames_in = 0, lines_out = 0;
    // Print every pose that is final; false when stdout fails (a full disk; a closed pipe ends
    // the process with SIGPIPE before that).
    auto drain = [&]() {
        while (trk->next_pose(p)) {
            if (!print(p)) return false;
            ++lines_out;
        }
        return true;
    };
    auto write_failed = [&]() {
        return silo::cli::fail(tool, "cannot write the line of frame " + std::to_string(p.frame) + " to stdout: " + std::strerror(errno));
    };
    for (;;) {
        bool got = false;
        if (const auto r = src->next(fr, got); !r) {
            // The stream ends at the bad frame: the ones before it are finished as at a clean end.
            trk->finish();
            if (!drain()) return write_failed();
            return silo::cli::fail(tool, r.description(),
                                   "the stream ends there: " + std::to_string(frames_in) + " frames were read before it and " +
                                       std::to_string(lines_out) + " lines printed" +
                                       (lines_out ? " (frames 0.." + std::to_string(lines_out - 1) + ")" : std::string()));
        }
        if (!got) break;
        ++frames_in;
        const auto rep = trk->push_rgb({reinterpret_cast<const silo::rgb8*>(fr.rgb.data()), fr.width, fr.height});
        if (rep.status != silo::tracker_status::ok && rep.status != silo::tracker_status::skipped)
            return silo::cli::fail(tool, "frame " + std::to_string(fr.number) + ": " + silo::to_string(rep.status));
        if (!drain()) return write_failed();
    }
    trk->finish();
    if (!drain()) return write_failed();
    return 0;
}
