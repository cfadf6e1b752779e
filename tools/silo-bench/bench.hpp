// tools/silo-bench/bench.hpp - what silo-bench's files share: the report a stage fills, the
// options and frames every stage sees, the timing helpers, and the stages themselves
// (stages_*.cpp; main.cpp lists them in stage_table()).
//
// Timings are CPU time of this thread (CLOCK_THREAD_CPUTIME_ID), best of
// several runs: "on one core", and a busy machine does not stretch them
// (its caches and memory bus are still shared).
#pragma once

#include "silo/io/silo_file_writer.hpp"
#include "silo/library/pose_library.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <time.h>

namespace silo::bench {

inline constexpr int bench_w = 320, bench_h = 240;

inline double dbl(std::size_t v) { return static_cast<double>(v); }

inline double cpu_now() {
    timespec ts{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Best (smallest) CPU seconds of one call of fn over at least min_reps runs and about
/// `budget` seconds in all.
template <class F>
double best_seconds(F&& fn, int min_reps, double budget) {
    double best = 1e30, spent = 0;
    for (int r = 0; r < min_reps || spent < budget; ++r) {
        const double t0 = cpu_now();
        fn();
        const double s = cpu_now() - t0;
        best = std::min(best, s);
        spent += s;
        if (r > 10000) break;
    }
    return std::max(best, 1e-9);
}

// --- reports ------------------------------------------------------------------

struct metric {
    std::string key;
    double value = 0;
    std::string unit;
};

struct stage_report {
    std::string status = "ok"; ///< ok, skipped, missing, failed
    std::string note;
    std::vector<metric> metrics;
    std::string table_title;
    std::vector<std::string> columns;
    std::vector<std::vector<double>> rows;
    void add(std::string key, double value, std::string unit) { metrics.push_back({std::move(key), value, std::move(unit)}); }
    const metric* find(const std::string& key) const {
        for (const metric& m : metrics)
            if (m.key == key) return &m;
        return nullptr;
    }
};

struct options {
    std::string library, data, python;
    std::vector<std::string> stages;
    bool quick = false, json = false, no_peers = false;
    std::size_t max_views = 1000000;
};

// Frames of the segmentation stage, kept for the describe stage and the peers.
struct context {
    options opt;
    double bandwidth = 0; ///< bytes/s, measured on first use
    std::string data_note;
    std::vector<std::vector<std::uint8_t>> frames; ///< 320 x 240 RGB
    std::vector<std::vector<std::uint8_t>> masks;  ///< segmentation output, 0/255
    std::vector<std::uint8_t> dt_mask;             ///< the distance-transform input
    silo::io::mapped_file library_file;
    silo::pose_library_view library;
};

// --- the stages (stage_table() in main.cpp) ---------------------------------------------------

using stage_fn = void (*)(context&, stage_report&);
struct stage_def {
    const char* name;
    const char* what;
    stage_fn run; ///< null: the stage is planned but not written yet (reported as "missing")
};

// stages_image.cpp
void stage_bandwidth(context& c, stage_report& r);
void stage_segment(context& c, stage_report& r);
void stage_distance(context& c, stage_report& r);
void stage_describe(context& c, stage_report& r);
// stages_scan.cpp
void stage_scan(context& c, stage_report& r);
void stage_viterbi(context& c, stage_report& r);
void stage_smooth(context& c, stage_report& r);
// stages_lookup.cpp
void stage_restricted(context& c, stage_report& r);
void stage_lookup(context& c, stage_report& r);
// stages_track.cpp
void stage_track(context& c, stage_report& r);
void stage_refine(context& c, stage_report& r);
void stage_threads(context& c, stage_report& r);

/// The last-level cache as the CPU reports it (stages_image.cpp).
std::size_t last_level_cache_bytes();
/// The machine's read bandwidth in bytes/s, measured on first use (stages_image.cpp).
double bandwidth(context& c);
/// The segmentation stage's frames: CDnet (cropped to 320 x 240) or synthetic moving blobs.
void ensure_frames(context& c);
/// The distance-transform input: the largest segmented mask, or a synthetic figure.
void ensure_dt_mask(context& c);

// The held-out walk (not in data/mocap), as silo-render draws it with --in-place: every 4th frame
// (120 -> 30 frames/s), side view (azimuth 90), figure 150 px tall, 320 x 240.
inline constexpr const char* bench_clip = "data/eval/mocap/asf-amc/16/16_15.amc";
/// The masks of bench_clip, rendered in-process; false (r skipped, saying why) without a library
/// or the clip (stages_lookup.cpp).
bool clip_for_tracking(context& c, stage_report& r, std::vector<std::vector<std::uint8_t>>& masks);

// --- OpenCV peers (peers.cpp) and output (report.cpp) ------------------------------------------

struct peers_result {
    bool ok = false;
    std::string note, version;
    double mog2_fps = 0, dt_per_s = 0, dt5_per_s = 0;
};
/// bench/opencv_peers.py on the same frames and mask.
peers_result run_peers(context& c);

struct run_output {
    std::vector<std::pair<const stage_def*, stage_report>> stages;
    double peak_rss = 0, load = 0;
};

void print_text(const context& c, const run_output& o);
void print_json(const context& c, const run_output& o);

} // namespace silo::bench
