// silo-bench: throughput of every pipeline stage on one core, beside the
// machine's memory bandwidth and, where present, OpenCV's figures for the same
// inputs (issue 8).  Text by default, --json for a machine-readable report.
//
//   silo-bench [--library LIB.silo] [--data DIR] [--stage NAME[,NAME]] [--quick] [--json]
//
// Adding a stage (e.g. `refine`): write a function
//   void stage_NAME(context& c, stage_report& r)
// that fills r.metrics (and r.table if it has one), and point its row of
// stage_table() at it.  The row already exists for refine, with no
// function yet, so it shows as "missing" in every report until then.
//
// Timings are CPU time of this thread (CLOCK_THREAD_CPUTIME_ID), best of
// several runs: "on one core", and a busy machine does not stretch them
// (its caches and memory bus are still shared).
#include "common/batch_lookup.hpp"
#include "common/cli.hpp"
#include "silo/pipeline/refine_track.hpp"

#include "silo/features/distance_transform.hpp"
#include "silo/features/silhouette_descriptor.hpp"
#include "silo/io/frame_source.hpp"
#include "silo/io/silo_file_writer.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/library/scan_kernels.hpp"
#include "silo/library/silo_file.hpp"
#include "silo/segment/background_model.hpp"
#include "silo/segment/foreground.hpp"
#include "silo/segment/online_background.hpp"
#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/render_silhouette.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion_retarget.hpp"
#include "silo/library/restricted_lookup.hpp"
#include "silo/track/spline_smooth.hpp"
#include "silo/track/tracker.hpp"
#include "silo/track/viterbi.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

namespace {

constexpr const char* tool = "silo-bench";
constexpr int bench_w = 320, bench_h = 240;

double dbl(std::size_t v) { return static_cast<double>(v); }

double cpu_now() {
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

// --- bandwidth ------------------------------------------------------------------

std::size_t last_level_cache_bytes() {
    long l3 = ::sysconf(_SC_LEVEL3_CACHE_SIZE);
    if (l3 <= 0) l3 = ::sysconf(_SC_LEVEL2_CACHE_SIZE);
    return l3 > 0 ? static_cast<std::size_t>(l3) : std::size_t{32} << 20;
}

// A plain sequential read: sum of 64-bit words, four accumulators so the adds never limit it.
__attribute__((noinline)) std::uint64_t read_all(const std::uint64_t* p, std::size_t n) {
    std::uint64_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    for (std::size_t i = 0; i + 4 <= n; i += 4) {
        s0 += p[i];
        s1 += p[i + 1];
        s2 += p[i + 2];
        s3 += p[i + 3];
    }
    return s0 + s1 + s2 + s3;
}

// Buffer: 1 GB (--quick: 64 MB, still twice the 32 MB L3 of the machines measured), far past
// any last-level cache.  CPUID's L3 size is not trusted (under a hypervisor it reported 533 MB
// where reads of 64 MB already ran at the DRAM rate), so the size does not depend on it.
std::size_t probe_bytes(const options& o) { return o.quick ? std::size_t{64} << 20 : std::size_t{1} << 30; }

double probe_in_this_process(const options& o) {
    const std::size_t bytes = probe_bytes(o);
    std::vector<std::uint64_t> buf(bytes / 8);
    for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = i; // touch every page first
    volatile std::uint64_t sink = 0;
    const double s = best_seconds([&] { sink = sink + read_all(buf.data(), buf.size()); }, o.quick ? 2 : 7, 0);
    return dbl(bytes) / s;
}

// The probe runs in a child process, so its buffer does not count in silo-bench's peak memory.
double probe_bandwidth(const options& o) {
    int fd[2];
    if (::pipe(fd) != 0) return probe_in_this_process(o);
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(fd[0]);
        ::close(fd[1]);
        return probe_in_this_process(o);
    }
    if (pid == 0) {
        ::close(fd[0]);
        const double bw = probe_in_this_process(o);
        const ssize_t w = ::write(fd[1], &bw, sizeof bw);
        ::_exit(w == ssize_t(sizeof bw) ? 0 : 1);
    }
    ::close(fd[1]);
    double bw = 0;
    const ssize_t got = ::read(fd[0], &bw, sizeof bw);
    ::close(fd[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    return got == ssize_t(sizeof bw) && bw > 0 ? bw : probe_in_this_process(o);
}

double measure_bandwidth(const options& o, stage_report* r) {
    const double bw = probe_bandwidth(o);
    if (r) {
        r->add("read_bytes_per_s", bw, "B/s");
        r->add("buffer_bytes", dbl(probe_bytes(o)), "B");
        r->add("last_level_cache_bytes_cpuid", dbl(last_level_cache_bytes()), "B");
        r->note = "sequential read (sum of 64-bit words) of a 1 GB buffer (--quick: 64 MB), best of several, "
                  "in a child process";
    }
    return bw;
}

double bandwidth(context& c) {
    if (c.bandwidth <= 0) c.bandwidth = measure_bandwidth(c.opt, nullptr);
    return c.bandwidth;
}

void stage_bandwidth(context& c, stage_report& r) { c.bandwidth = measure_bandwidth(c.opt, &r); }

// --- frames: CDnet (cropped to 320 x 240) or synthetic moving blobs ------------------

std::string find_data(const options& o) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!o.data.empty()) return o.data;
    if (const char* e = std::getenv("SILO_BENCH_DATA"); e && *e) return e;
    std::vector<fs::path> tries;
    if (const char* e = std::getenv("SILO_SHARED_DIR"); e && *e) tries.push_back(fs::path(e) / "data/video/cdnet-pedestrians");
    tries.push_back("../shared/data/video/cdnet-pedestrians"); // beside the checkout, run from its root
    for (const fs::path& p : tries)
        if (fs::is_directory(p, ec)) return p.string();
    return {};
}

// Person-like blobs (body ellipse + head) crossing a textured background, with sensor noise.
void synthetic_frames(std::size_t n, context& c) {
    std::mt19937 rng(8);
    std::vector<std::uint8_t> bg(std::size_t(bench_w) * bench_h * 3);
    for (int y = 0; y < bench_h; ++y)
        for (int x = 0; x < bench_w; ++x)
            for (int k = 0; k < 3; ++k)
                bg[(std::size_t(y) * bench_w + x) * 3 + k] =
                    static_cast<std::uint8_t>(60 + (x * (k + 1) + y * 2) % 120 + int(rng() % 16));
    for (std::size_t f = 0; f < n; ++f) {
        std::vector<std::uint8_t> img = bg;
        const double cx0 = 20 + std::fmod(2.5 * dbl(f), 280.0), cx1 = 300 - std::fmod(1.7 * dbl(f), 280.0);
        for (int y = 0; y < bench_h; ++y)
            for (int x = 0; x < bench_w; ++x) {
                std::uint8_t* p = &img[(std::size_t(y) * bench_w + x) * 3];
                const int noise = int(rng() % 7) - 3;
                bool person = false;
                for (const double cx : {cx0, cx1}) {
                    const double bx = (x - cx) / 14.0, by = (y - 150.0) / 55.0;
                    const double hx = (x - cx) / 8.0, hy = (y - 85.0) / 9.0;
                    person = person || bx * bx + by * by < 1 || hx * hx + hy * hy < 1;
                }
                for (int k = 0; k < 3; ++k) {
                    const int v = person ? 200 - 60 * k : p[k] + noise;
                    p[k] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
                }
            }
        c.frames.push_back(std::move(img));
    }
}

// CDnet frames from `dir` (or its frames/ folder), from frame 300 on (people in view), centre-cropped.
bool load_frames(const std::string& dir, std::size_t n, context& c, std::string& err) {
    namespace fs = std::filesystem;
    std::error_code ec;
    std::string input = dir;
    if (fs::is_directory(fs::path(dir) / "frames", ec)) input = (fs::path(dir) / "frames").string();
    std::unique_ptr<silo::io::frame_source> src;
    silo::io::parse_result pr = silo::io::open_frame_source(input, src);
    if (!pr) {
        err = pr.description();
        return false;
    }
    if (src->width() < bench_w || src->height() < bench_h) {
        err = input + ": frames are smaller than 320 x 240";
        return false;
    }
    std::int64_t skipped = 0;
    if (src->frame_count() > std::int64_t(n) + 300) src->skip(299, skipped);
    const int ox = (src->width() - bench_w) / 2, oy = (src->height() - bench_h) / 2;
    silo::io::frame f;
    while (c.frames.size() < n) {
        bool got = false;
        pr = src->next(f, got);
        if (!pr) {
            err = pr.description();
            return false;
        }
        if (!got) break;
        std::vector<std::uint8_t> img(std::size_t(bench_w) * bench_h * 3);
        for (int y = 0; y < bench_h; ++y)
            std::memcpy(&img[std::size_t(y) * bench_w * 3], &f.rgb[(std::size_t(y + oy) * f.width + ox) * 3], bench_w * 3);
        c.frames.push_back(std::move(img));
    }
    if (c.frames.empty()) {
        err = input + ": no frames";
        return false;
    }
    c.data_note = std::to_string(c.frames.size()) + " frames of " + input + " from frame " +
                  std::to_string(skipped + 1) + ", centre-cropped from " + std::to_string(src->width()) + " x " +
                  std::to_string(src->height()) + " to 320 x 240";
    return true;
}

void ensure_frames(context& c) {
    if (!c.frames.empty()) return;
    const std::size_t n = c.opt.quick ? 12 : 300;
    const std::string dir = find_data(c.opt);
    std::string err;
    if (!dir.empty() && load_frames(dir, n, c, err)) return;
    c.frames.clear();
    synthetic_frames(n, c);
    c.data_note = std::to_string(n) + " synthetic 320 x 240 frames (two moving person-like blobs)" +
                  (dir.empty() ? std::string(": no CDnet data (--data DIR or SILO_BENCH_DATA)") : ": " + err);
}

silo::rgb_view rgb_of(const std::vector<std::uint8_t>& f) {
    return {reinterpret_cast<const silo::rgb8*>(f.data()), bench_w, bench_h};
}

// --- segmentation -------------------------------------------------------------------

void stage_segment(context& c, stage_report& r) {
    ensure_frames(c);
    const int w = bench_w, h = bench_h;
    const std::size_t n = std::size_t(w) * h;
    std::vector<silo::background_pixel> model(n);
    const silo::mutable_background_view mv(model.data(), w, h);
    {
        std::vector<std::byte> mem(silo::batch_background::required_bytes(w, h, 64));
        silo::batch_background bb(mem, w, h, 64);
        bb.expect_frames(static_cast<long>(c.frames.size()));
        for (const auto& f : c.frames) {
            if (bb.wants_next()) bb.add(rgb_of(f));
            else bb.pass();
        }
        if (!bb.estimate(mv)) {
            r.status = "failed";
            r.note = "background estimate failed";
            return;
        }
    }
    std::vector<std::byte> fg_mem(silo::foreground_workspace::required_bytes(w, h));
    silo::foreground_workspace ws(fg_mem, w, h);
    std::vector<std::uint8_t> mask(n);
    const silo::foreground_options fo{};
    c.masks.assign(c.frames.size(), {});
    bool failed = false;
    // Batch model (silo-segment's default for files): labelling, graph cut, components.
    const double batch_s = best_seconds(
        [&] {
            for (std::size_t i = 0; i < c.frames.size(); ++i) {
                const auto fr = silo::segment_foreground(rgb_of(c.frames[i]), mv, ws, silo::mutable_mask_view(mask.data(), w, h), fo);
                failed = failed || !fr;
                c.masks[i] = mask;
            }
        },
        c.opt.quick ? 1 : 3, c.opt.quick ? 0 : 1.0);
    // Online model (what MOG2 does): the same plus the per-frame model update.
    std::vector<silo::background_pixel> online_model = model;
    const silo::mutable_background_view omv(online_model.data(), w, h);
    const double online_s = best_seconds(
        [&] {
            std::copy(model.begin(), model.end(), online_model.begin());
            silo::online_background ob(omv, silo::online_background_options{}, {});
            ob.adopt();
            for (const auto& f : c.frames) {
                const auto fr = silo::segment_foreground(rgb_of(f), omv, ws, silo::mutable_mask_view(mask.data(), w, h), fo);
                failed = failed || !fr;
                ob.update(ws);
            }
        },
        c.opt.quick ? 1 : 3, c.opt.quick ? 0 : 1.0);
    if (failed) {
        r.status = "failed";
        r.note = "segment_foreground failed";
        return;
    }
    const double nf = dbl(c.frames.size());
    r.add("fps", nf / batch_s, "frames/s");
    r.add("online_fps", nf / online_s, "frames/s");
    r.add("frames", nf, "frames");
    r.note = c.data_note + "; fps: batch model (estimated once, untimed), online_fps: + online update per frame";
}

// --- distance transform -------------------------------------------------------------

// The mask of a frame with a person in it (the largest segmented mask), or a synthetic figure.
void ensure_dt_mask(context& c) {
    if (!c.dt_mask.empty()) return;
    std::size_t best = 0, area = 0;
    for (std::size_t i = 0; i < c.masks.size(); ++i) {
        const auto a = static_cast<std::size_t>(std::count_if(c.masks[i].begin(), c.masks[i].end(), [](std::uint8_t v) { return v != 0; }));
        if (a > area) {
            area = a;
            best = i;
        }
    }
    if (area > 0) {
        c.dt_mask = c.masks[best];
        return;
    }
    c.dt_mask.assign(std::size_t(bench_w) * bench_h, 0);
    for (int y = 0; y < bench_h; ++y)
        for (int x = 0; x < bench_w; ++x) {
            const double bx = (x - 160.0) / 16.0, by = (y - 150.0) / 60.0, hx = (x - 160.0) / 9.0, hy = (y - 80.0) / 10.0;
            if (bx * bx + by * by < 1 || hx * hx + hy * hy < 1) c.dt_mask[std::size_t(y) * bench_w + x] = 255;
        }
}

void stage_distance(context& c, stage_report& r) {
    ensure_dt_mask(c);
    std::vector<std::byte> ws(silo::distance_transform_workspace_bytes(bench_w, bench_h));
    std::vector<float> out(std::size_t(bench_w) * bench_h);
    const silo::mask_view m(c.dt_mask.data(), bench_w, bench_h);
    const silo::mutable_float_view ov(out.data(), bench_w, bench_h);
    constexpr int reps = 50;
    bool ok = true;
    const double s = best_seconds(
        [&] {
            for (int i = 0; i < reps; ++i) ok = ok && silo::distance_transform(m, ws, ov, {}, silo::dt_seeds::zero) == silo::dt_status::ok;
        },
        3, c.opt.quick ? 0 : 0.5);
    if (!ok) {
        r.status = "failed";
        return;
    }
    r.add("transforms_per_s", reps / s, "1/s");
    r.note = "exact Euclidean, 320 x 240 float output, distance to the nearest zero pixel (OpenCV's meaning)";
}

// --- contour + descriptor ---------------------------------------------------------------

void stage_describe(context& c, stage_report& r) {
    ensure_dt_mask(c);
    std::vector<const std::vector<std::uint8_t>*> masks;
    for (const auto& m : c.masks)
        if (std::any_of(m.begin(), m.end(), [](std::uint8_t v) { return v != 0; })) masks.push_back(&m);
    if (masks.empty()) masks.push_back(&c.dt_mask);
    std::vector<std::byte> ws(silo::describe_workspace_bytes(bench_w, bench_h) + 8);
    silo::silhouette_descriptor d{};
    silo::silhouette_frame fr{};
    bool ok = true;
    const double s = best_seconds(
        [&] {
            for (const auto* m : masks)
                ok = ok && silo::describe_silhouette(silo::mask_view(m->data(), bench_w, bench_h), ws, d, fr) ==
                               silo::describe_status::ok;
        },
        3, c.opt.quick ? 0 : 0.5);
    if (!ok) {
        r.status = "failed";
        r.note = "describe_silhouette failed";
        return;
    }
    r.add("silhouettes_per_s", dbl(masks.size()) / s, "1/s");
    r.note = "trace_contour + turning angle + 56 border points (describe_silhouette) on " + std::to_string(masks.size()) +
             " segmented 320 x 240 masks";
}

// --- lookup scan ------------------------------------------------------------------------

using sad_fn = void (*)(const silo::silhouette_descriptor*, std::size_t, const std::uint8_t*, std::uint16_t*) noexcept;

// Both kernels block by block (scan_scores_batch's pattern) with chosen variants.
void fused(sad_fn t, sad_fn ch, const silo::silhouette_descriptor* v, std::size_t n, const std::uint8_t* q,
           const std::uint8_t* grid, std::uint16_t* ot, std::uint16_t* oc) {
    for (std::size_t b = 0; b < n; b += silo::scan_block_views) {
        const std::size_t k = std::min(silo::scan_block_views, n - b);
        t(v + b, k, q, ot + b);
        ch(v + b, k, grid, oc + b);
    }
}

// The chamfer grid of a descriptor's own border: distance transform in 1/200-height cells, clamped to 255.
std::vector<std::uint8_t> grid_of(const silo::silhouette_descriptor& d) {
    const int side = static_cast<int>(silo::chamfer_grid_side);
    std::vector<silo::point2i> seeds;
    for (const auto& b : d.border) seeds.push_back({b[0] + 128, b[1] + 128});
    std::vector<float> dist(silo::chamfer_grid_bytes);
    std::vector<std::byte> ws(silo::distance_transform_workspace_bytes(side, side));
    silo::distance_transform(seeds, ws, silo::mutable_float_view(dist.data(), side, side));
    std::vector<std::uint8_t> g(silo::chamfer_grid_bytes);
    for (std::size_t i = 0; i < g.size(); ++i) g[i] = static_cast<std::uint8_t>(std::min(255.0f, std::round(dist[i])));
    return g;
}

void stage_scan(context& c, stage_report& r) {
    std::vector<silo::silhouette_descriptor> src;
    std::string what;
    if (!c.library.empty()) {
        const auto v = c.library.views();
        src.assign(v.begin(), v.end());
        what = "the VIEW records of " + c.opt.library + " (" + std::to_string(v.size()) + " views)";
    } else {
        std::mt19937 rng(3);
        src.resize(4096);
        for (auto& d : src) {
            for (auto& t : d.turning) t = static_cast<std::uint8_t>(118 + rng() % 21);
            for (auto& b : d.border) {
                b[0] = static_cast<std::int8_t>(int(rng() % 81) - 40);
                b[1] = static_cast<std::int8_t>(int(rng() % 201) - 100);
            }
        }
        what = "4096 random views (no --library given)";
    }
    if (src.empty()) {
        r.status = "skipped";
        r.note = "the library has no views";
        return;
    }
    std::vector<std::size_t> sizes = {10000, 100000, 1000000};
    if (c.opt.quick) sizes = {10000};
    while (!sizes.empty() && sizes.back() > c.opt.max_views) sizes.pop_back();
    if (sizes.empty()) sizes.push_back(std::max<std::size_t>(c.opt.max_views, 1));
    const std::size_t nmax = sizes.back();
    std::vector<silo::silhouette_descriptor> views(nmax);
    for (std::size_t i = 0; i < nmax; ++i) views[i] = src[i % src.size()];
    // Query: a view from the middle of the library, slightly perturbed; grid from its border.
    silo::silhouette_descriptor q = src[src.size() / 2];
    for (std::size_t i = 0; i < silo::descriptor_turning_samples; i += 5) q.turning[i] = static_cast<std::uint8_t>(q.turning[i] ^ 1);
    const std::vector<std::uint8_t> grid = grid_of(q);
    std::vector<std::uint16_t> ot(nmax), oc(nmax);
    const double bw = bandwidth(c);
    constexpr double rec = sizeof(silo::silhouette_descriptor);
    const double budget = c.opt.quick ? 0.02 : 0.4;

    r.table_title = std::string("scan_scores_batch (turning SAD: ") + silo::turning_sad_variant() +
                    ", chamfer: " + silo::border_chamfer_variant() + ") by library size";
    r.columns = {"views", "views_per_s", "bytes_per_s", "fraction_of_read_bandwidth"};
    for (const std::size_t n : sizes) {
        const double s = best_seconds([&] { silo::scan_scores_batch(views.data(), n, q.turning, grid.data(), ot.data(), oc.data()); },
                                      3, budget);
        r.rows.push_back({dbl(n), dbl(n) / s, dbl(n) * rec / s, dbl(n) * rec / s / bw});
    }
    // Variants at the largest size (the dispatch choice in scan_kernels.hpp rests on these).
    struct variant {
        const char* key;
        sad_fn t, ch; // null: that kernel is not run
    };
    std::vector<variant> vs = {
        {"portable", silo::turning_sad_batch_portable, silo::border_chamfer_batch_portable},
        {"dispatch", silo::turning_sad_batch, silo::border_chamfer_batch},
        {"turning_portable", silo::turning_sad_batch_portable, nullptr},
        {"chamfer_portable", nullptr, silo::border_chamfer_batch_portable},
        {"chamfer_scalar", nullptr, silo::border_chamfer_batch_scalar},
    };
#if SILO_SCAN_X86
    if (silo::scan_isa_detect() >= silo::scan_isa::avx2) {
        vs.push_back({"turning_avx2", silo::turning_sad_batch_avx2, nullptr});
        vs.push_back({"chamfer_avx2_gather", nullptr, silo::border_chamfer_batch_avx2});
        vs.push_back({"avx2_sad_scalar_chamfer", silo::turning_sad_batch_avx2, silo::border_chamfer_batch_scalar});
        vs.push_back({"avx2_sad_gather_chamfer", silo::turning_sad_batch_avx2, silo::border_chamfer_batch_avx2});
    }
    if (silo::scan_isa_detect() >= silo::scan_isa::avx512bw) {
        vs.push_back({"turning_avx512bw", silo::turning_sad_batch_avx512bw, nullptr});
        vs.push_back({"avx512_sad_scalar_chamfer", silo::turning_sad_batch_avx512bw, silo::border_chamfer_batch_scalar});
    }
#endif
    const std::size_t n = nmax;
    for (const variant& v : vs) {
        double s = 0;
        if (v.t && v.ch)
            s = best_seconds([&] { fused(v.t, v.ch, views.data(), n, q.turning, grid.data(), ot.data(), oc.data()); }, 3, budget);
        else if (v.t)
            s = best_seconds([&] { v.t(views.data(), n, q.turning, ot.data()); }, 3, budget);
        else
            s = best_seconds([&] { v.ch(views.data(), n, grid.data(), oc.data()); }, 3, budget);
        r.add(std::string(v.key) + "_views_per_s", dbl(n) / s, "views/s");
    }
    // lookup_scan's current pattern: each kernel over the whole range (two passes over memory).
    const double two = best_seconds(
        [&] {
            silo::turning_sad_batch(views.data(), n, q.turning, ot.data());
            silo::border_chamfer_batch(views.data(), n, grid.data(), oc.data());
        },
        3, budget);
    r.add("two_pass_views_per_s", dbl(n) / two, "views/s");
    const auto& last = r.rows.back();
    r.add("views_per_s", last[1], "views/s");
    r.add("bytes_per_s", last[2], "B/s");
    r.add("fraction_of_read_bandwidth", last[3], "");
    r.add("read_bytes_per_s", bw, "B/s");
    r.add("descriptor_bytes", rec, "B");
    r.note = what + ", replicated in memory; bytes are whole 248-byte records; variants at " + std::to_string(n) +
             " views; scores only (ranking is lookup.hpp's)";
}

// --- Viterbi step (K = 100) -----------------------------------------------------------

void stage_viterbi(context& c, stage_report& r) {
    constexpr std::size_t K = 100;
    using vit = silo::viterbi<K>;
    std::vector<vit::frame_record> storage(64);
    vit v(storage);
    std::mt19937 rng(5);
    std::vector<float> trans(K * K), unary(K * 64);
    for (auto& t : trans) t = static_cast<float>(rng() % 1000) * 0.01f;
    for (auto& u : unary) u = static_cast<float>(rng() % 1000) * 0.01f;
    std::int32_t fixed[64];
    const std::size_t steps = c.opt.quick ? 200 : 2000;
    bool ok = true;
    const double s = best_seconds(
        [&] {
            v.reset();
            for (std::size_t f = 0; f < steps; ++f) {
                const std::span<const float> u(unary.data() + (f % 64) * K, K);
                ok = ok && v.push(u, [&](std::size_t i, std::size_t j, std::size_t) { return trans[i * K + j]; }) ==
                               silo::viterbi_status::ok;
                v.commit(30, fixed);
            }
        },
        3, c.opt.quick ? 0 : 0.5);
    if (!ok) {
        r.status = "failed";
        return;
    }
    r.add("steps_per_s", dbl(steps) / s, "frames/s");
    r.note = "push (K = 100 candidates, 10^4 transitions from a table) + commit(delay 30) per frame; "
             "the tracker's transition cost (pose distance) is not included";
}

// --- spline smoothing -------------------------------------------------------------------

void stage_smooth(context& c, stage_report& r) {
    constexpr std::size_t n = 300, d = silo::library_parameter_count;
    std::vector<double> values(n * d), out(n * d), coeffs(silo::spline_coefficient_count(n, d));
    std::mt19937 rng(6);
    for (std::size_t i = 0; i < n * d; ++i) values[i] = std::sin(dbl(i) * 0.01) + 0.01 * static_cast<double>(rng() % 100);
    bool ok = true;
    const double s = best_seconds([&] { ok = ok && silo::smooth_spline(values, n, d, coeffs, out) == silo::spline_status::ok; },
                                  3, c.opt.quick ? 0 : 0.5);
    if (!ok) {
        r.status = "failed";
        return;
    }
    r.add("frames_per_s", dbl(n) / s, "frames/s");
    r.note = "smooth_spline of 300 frames x 38 parameters (blocks of 11, overlap 5)";
}

// --- tracking a rendered clip: restricted search and end-to-end -------------------------

// The held-out walk (not in data/mocap), as silo-render draws it with --in-place: every 4th frame
// (120 -> 30 frames/s), side view (azimuth 90), figure 150 px tall, 320 x 240.
constexpr const char* bench_clip = "data/eval/mocap/asf-amc/16/16_15.amc";

bool render_clip(std::size_t frames, std::vector<std::vector<std::uint8_t>>& masks, std::string& why) {
    silo::io::motion m;
    if (const auto r = silo::io::read_mocap_file(bench_clip, m, {}); !r) {
        why = r.description() + " (run from the repository root)";
        return false;
    }
    silo::io::mocap_landmark_map map;
    if (!silo::io::map_landmarks(m, map, why)) return false;
    std::vector<silo::landmark_set> lms;
    silo::io::motion_landmarks(m, map, lms);
    std::vector<silo::pose_vector> poses;
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    silo::io::retarget_frames(dims, lms, poses);
    std::vector<silo::pose_vector> clip;
    for (std::size_t i = 0; i < poses.size() && clip.size() < frames; i += 4) clip.push_back(poses[i]);
    if (clip.empty()) {
        why = std::string(bench_clip) + ": no frames";
        return false;
    }
    // In place (pelvis at the image centre): lookup and chaining see the silhouette's shape and box,
    // not where it is, so the path does not change what is measured.
    const double scale = 150.0 / dims.stature;
    const double az = 90.0 * std::numbers::pi / 180.0;
    masks.clear();
    for (const silo::pose_vector& q : clip) {
        silo::body_pose_frames fk;
        silo::forward_kinematics(dims, q, fk);
        std::array<silo::part_shape, silo::body_part_count> shapes;
        silo::body_part_shapes(dims, fk, shapes, silo::body_shape::normal);
        std::vector<std::uint8_t> mask(std::size_t(bench_w) * bench_h, 0);
        silo::render_silhouette(shapes, silo::ortho_camera{az, 0.0, scale, bench_w / 2.0, bench_h / 2.0}, {mask.data(), bench_w, bench_h});
        masks.push_back(std::move(mask));
    }
    return true;
}

bool clip_for_tracking(context& c, stage_report& r, std::vector<std::vector<std::uint8_t>>& masks) {
    if (c.library.empty()) {
        r.status = "skipped";
        r.note = "needs --library (e.g. silo-pack data/mocap -o default.silo)";
        return false;
    }
    std::string why;
    if (!render_clip(c.opt.quick ? 30 : 100, masks, why)) {
        r.status = "skipped";
        r.note = why;
        return false;
    }
    return true;
}

void stage_restricted(context& c, stage_report& r) {
    std::vector<std::vector<std::uint8_t>> masks;
    if (!clip_for_tracking(c, r, masks)) return;
    const silo::pose_library_view& lib = c.library;
    const std::size_t views = lib.views().size(), k = 50;
    std::vector<std::byte> ows(silo::observe_workspace_bytes(bench_w, bench_h)), lws(silo::lookup_workspace_bytes(views));
    auto obs = std::make_unique<silo::observed_silhouette>();
    r.table_title = "per schedule (full_every: whole-library scan every N frames, 0 = only to start or recover)";
    r.columns = {"full_every", "mean_examined_fraction", "pool_a_examined_fraction", "recall_mean", "recall_worst",
                 "candidate_recall_mean", "full_scans", "pool_a_views_per_s"};
    for (const std::uint32_t every : {10u, 0u}) {
        silo::restricted_lookup_options ro;
        ro.enabled = true;
        ro.full_scan_every = every;
        std::vector<std::byte> st(silo::restricted_lookup_storage_bytes(views, k, lib.neighbours().max_neighbours(), ro));
        silo::restricted_lookup rl;
        if (!rl.init(lib, k, st, ro)) {
            r.status = "failed";
            return;
        }
        double examined = 0, pool_a = 0, recall = 0, worst = 1, cand = 0, pool_a_seconds = 0, pool_a_scored = 0;
        std::size_t frames = 0, a_frames = 0, full = 0, scored = 0;
        std::vector<silo::lookup_hit> lin(k), res(k), prev;
        for (const auto& m : masks) {
            if (silo::observe_silhouette({m.data(), bench_w, bench_h}, ows, *obs) != silo::describe_status::ok) continue;
            lin.resize(k);
            lin.resize(silo::lookup_scan(*obs, lib.views(), lws, lin));
            // Pool A's reach, before the search moves on: how many of the linear top 50 it holds.
            if (!prev.empty()) {
                std::vector<std::uint32_t> seeds;
                for (const auto& h : prev) seeds.push_back(h.view);
                silo::restricted_lookup probe;
                std::vector<std::byte> pst(st.size());
                probe.init(lib, k, pst, ro);
                const auto pool = probe.pool_of(seeds);
                std::size_t in = 0;
                for (const auto& h : lin)
                    in += std::any_of(pool.begin(), pool.end(), [&](const silo::view_range& v) { return h.view >= v.first && h.view < v.first + v.count; });
                cand += dbl(in) / dbl(lin.size());
            }
            res.resize(k);
            silo::restricted_lookup_report rep;
            const double t0 = cpu_now();
            res.resize(rl.search(*obs, lws, res, {}, &rep));
            const double t = cpu_now() - t0;
            prev = res;
            examined += dbl(rep.examined) / dbl(views);
            full += rep.full_scan;
            if (!rep.full_scan) {
                pool_a += dbl(rep.pool_a_views) / dbl(views);
                pool_a_seconds += t;
                pool_a_scored += dbl(rep.pool_a_views);
                ++a_frames;
            }
            ++frames;
            if (frames == 1) continue; // the first frame is a full scan by construction
            std::size_t common = 0;
            for (const auto& h : res)
                common += std::any_of(lin.begin(), lin.end(), [&](const silo::lookup_hit& l) { return l.view == h.view; });
            const double rc = dbl(common) / dbl(lin.size());
            recall += rc;
            worst = std::min(worst, rc);
            ++scored;
        }
        if (scored == 0) {
            r.status = "failed";
            r.note = "no frame of the clip could be observed";
            return;
        }
        r.rows.push_back({dbl(every), examined / dbl(frames), a_frames ? pool_a / dbl(a_frames) : 0.0, recall / dbl(scored), worst,
                          cand / dbl(scored), dbl(full), pool_a_seconds > 0 ? pool_a_scored / pool_a_seconds : 0.0});
        const std::string key = "full_every_" + std::to_string(every) + "_";
        r.add(key + "examined_fraction", examined / dbl(frames), "");
        r.add(key + "recall_mean", recall / dbl(scored), "");
        r.add(key + "recall_worst", worst, "");
        r.add(key + "candidate_recall_mean", cand / dbl(scored), "");
    }
    r.add("neighbours_k", lib.neighbours().max_neighbours(), "");
    r.add("neighbour_threshold_mm", lib.neighbours().threshold_m() * 1000.0, "");
    r.note = std::string(bench_clip) + " rendered in-process (as silo-render --in-place: side view, 150 px, 320 x 240, " + std::to_string(masks.size()) +
             " frames); recall = |restricted top 50 & linear top 50| / 50 over frames 2.., candidate recall = share of the "
             "linear top 50 inside a pool built from the 50 returned hits (the search seeds from its best seed_hits, so its real pool is larger); azimuths +-1; poor-match recovery at 1.5x the running best chamfer" +
             (lib.neighbours().empty() ? "; the library has NO neighbour table (pool A = the hit poses only)" : "");
}

// The lookup's rank fusion, bounded memory (lookup_scan: heaps of the 4096 best scores) against
// the first version (lookup_scan_per_view: 4 bytes a view), per frame of the rendered walk, on the
// library and on its views repeated 10 times (issue 14's "library 10x larger").
void stage_lookup(context& c, stage_report& r) {
    std::vector<std::vector<std::uint8_t>> masks;
    if (!clip_for_tracking(c, r, masks)) return;
    const auto base = c.library.views();
    std::vector<std::byte> ows(silo::observe_workspace_bytes(bench_w, bench_h));
    std::vector<std::unique_ptr<silo::observed_silhouette>> obs;
    for (const auto& m : masks) {
        auto o = std::make_unique<silo::observed_silhouette>();
        if (silo::observe_silhouette({m.data(), bench_w, bench_h}, ows, *o) == silo::describe_status::ok) obs.push_back(std::move(o));
    }
    r.table_title = "lookup_scan (bounded) vs lookup_scan_per_view, 50 hits, per frame (observation excluded)";
    r.columns = {"library_views", "per_view_ms", "bounded_ms", "bounded_vs_per_view", "per_view_workspace_bytes",
                 "bounded_workspace_bytes", "fallback_frames", "same_hits"};
    for (const std::size_t times : {std::size_t(1), std::size_t(10)}) {
        std::vector<silo::silhouette_descriptor> views;
        views.reserve(base.size() * times);
        for (std::size_t t = 0; t < times; ++t) views.insert(views.end(), base.begin(), base.end());
        std::vector<std::byte> pws(silo::lookup_per_view_workspace_bytes(views.size())), bws(silo::lookup_workspace_bytes(views.size()));
        silo::lookup_options lo; // 50 hits
        std::vector<silo::lookup_hit> a(lo.hits), b(lo.hits);
        double fallbacks = 0;
        bool same = true;
        for (const auto& o : obs) {
            std::uint32_t passes = 0;
            const std::size_t na = silo::lookup_scan_per_view(*o, views, pws, a, lo), nb = silo::lookup_scan(*o, views, bws, b, lo, &passes);
            fallbacks += passes > 1;
            same = same && na == nb;
            for (std::size_t i = 0; same && i < na; ++i) same = a[i].view == b[i].view && a[i].rank_sum == b[i].rank_sum;
        }
        const int reps = c.opt.quick ? 1 : 3;
        const double sp = best_seconds([&] { for (const auto& o : obs) silo::lookup_scan_per_view(*o, views, pws, a, lo); }, reps, 0);
        const double sb = best_seconds([&] { for (const auto& o : obs) silo::lookup_scan(*o, views, bws, b, lo); }, reps, 0);
        const double n = dbl(obs.size());
        r.rows.push_back({dbl(views.size()), 1e3 * sp / n, 1e3 * sb / n, sb / sp, dbl(pws.size()), dbl(bws.size()), fallbacks, dbl(same)});
        const std::string key = times == 1 ? "" : "x10_";
        r.add(key + "per_view_ms", 1e3 * sp / n, "ms");
        r.add(key + "bounded_ms", 1e3 * sb / n, "ms");
        r.add(key + "bounded_workspace_bytes", dbl(bws.size()), "B");
        r.add(key + "per_view_workspace_bytes", dbl(pws.size()), "B");
        if (!same) r.note += "HITS DIFFER between the two scans; ";
    }
    r.note += std::string(bench_clip) + " rendered in-process (side view, 150 px, 320 x 240, " + std::to_string(obs.size()) +
              " frames); x10: the library's VIEW records repeated ten times in memory; fallback_frames: frames whose ranks "
              "reached past the heaps (rescanned)";
}

// Tracker storage (tracker::storage_bytes) at 320 x 240 online, 0.5 s at 25 frames/s (13 frames
// of delay), by chain and hits, with the benchmark's library: issue 14's RAM budget.
void add_tracker_storage(const silo::pose_library_view& lib, stage_report& r) {
    using tracker_t = silo::tracker<128>;
    for (const bool second : {false, true})
        for (const std::size_t hits : {std::size_t(30), std::size_t(50)}) {
            silo::tracker_options o;
            o.second_order = second;
            o.lookup.hits = o.lookup.min_hits = hits;
            r.add(std::string("storage_online_") + (second ? "second" : "first") + "_order_hits_" + std::to_string(hits) + "_bytes",
                  dbl(tracker_t::storage_bytes(bench_w, bench_h, lib.views().size(), 14, o)), "B");
        }
}

void stage_track(context& c, stage_report& r) {
    std::vector<std::vector<std::uint8_t>> masks;
    if (!clip_for_tracking(c, r, masks)) return;
    const silo::pose_library_view& lib = c.library;
    const std::size_t n = masks.size(), d = silo::pose_parameter_count;
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    using tracker_t = silo::tracker<128>;
    r.table_title = "tracker push + decode + smoothing per frame, masks in memory";
    r.columns = {"second_order", "restricted", "hits", "frames_per_s", "ms_per_frame", "examined_fraction", "bounded_lookup"};
    for (const int mode : {0, 1, 2, 3, 4, 5}) {
        silo::tracker_options o;
        o.second_order = mode == 2 || mode == 3 || mode == 5;
        o.restricted.enabled = mode == 1 || mode == 3;
        o.lookup.per_view = mode < 4; // silo-track's batch default; rows 4-5: bounded (its --online default)
        if (o.second_order) o.lookup.hits = o.lookup.min_hits = 30; // silo-track's advice for --second-order
        std::vector<std::byte> storage(tracker_t::storage_bytes(bench_w, bench_h, lib.views().size(), n, o));
        auto trk = std::make_unique<tracker_t>();
        std::vector<std::int32_t> path(n);
        std::vector<double> raw(n * d), out(n * d), coeffs(silo::spline_coefficient_count(n, d));
        double examined = 0;
        bool ok = true;
        const double s = best_seconds(
            [&] {
                ok = ok && trk->init(lib, dims, bench_w, bench_h, n, storage, o) == silo::tracker_status::ok;
                examined = 0;
                for (const auto& m : masks) examined += dbl(trk->push({m.data(), bench_w, bench_h}).examined);
                ok = ok && trk->decode(path) == n;
                for (std::size_t f = 0; f < n; ++f)
                    if (path[f] != silo::viterbi_skipped) {
                        const silo::pose_vector q = trk->pose(f, path[f]);
                        for (std::size_t j = 0; j < d; ++j) raw[f * d + j] = q[int(j)];
                    }
                silo::fill_skipped_poses(path, raw);
                ok = ok && silo::smooth_poses(raw, n, coeffs, out) == silo::spline_status::ok;
            },
            c.opt.quick ? 1 : 3, 0);
        if (!ok) {
            r.status = "failed";
            return;
        }
        r.rows.push_back({dbl(o.second_order), dbl(o.restricted.enabled), dbl(o.lookup.hits), dbl(n) / s, 1e3 * s / dbl(n),
                          examined / dbl(n) / dbl(lib.views().size()), dbl(!o.lookup.per_view)});
        const std::string key = std::string(o.second_order ? "second_order" : "first_order") + (o.restricted.enabled ? "_restricted" : "") +
                                (o.lookup.per_view ? "" : "_bounded_lookup");
        r.add(key + "_fps", dbl(n) / s, "frames/s");
    }
    r.add("fps", r.rows[0][3], "frames/s");
    add_tracker_storage(lib, r);
    r.note = std::string(bench_clip) + " rendered in-process (as silo-render --in-place: side view, 150 px, 320 x 240, " + std::to_string(n) +
             " frames); refinement off; from masks (segmentation not included: see the segment stage); restricted: "
             "pool B only to start or recover (the default)";
}

double wall_now() {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Chained poses of a pushed clip: decode, skipped frames filled (n x 38).
template <class Tracker>
bool decoded_poses(const Tracker& trk, std::size_t n, std::vector<double>& raw) {
    const std::size_t d = silo::pose_parameter_count;
    std::vector<std::int32_t> path(n);
    if (trk.decode(path) != n) return false;
    raw.assign(n * d, 0.0);
    for (std::size_t f = 0; f < n; ++f)
        if (path[f] != silo::viterbi_skipped) {
            const silo::pose_vector q = trk.pose(f, path[f]);
            for (std::size_t j = 0; j < d; ++j) raw[f * d + j] = q[int(j)];
        }
    silo::fill_skipped_poses(path, raw);
    return true;
}

// End-to-end with refinement (silo-track --refine --refine-evals 600): push + decode + smoothing +
// refine_track (which fits the splines itself), first- and second-order chains, linear lookup.
void stage_refine(context& c, stage_report& r) {
    std::vector<std::vector<std::uint8_t>> masks;
    if (!clip_for_tracking(c, r, masks)) return;
    const silo::pose_library_view& lib = c.library;
    const std::size_t n = masks.size(), d = silo::pose_parameter_count;
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    using tracker_t = silo::tracker<128>;
    r.table_title = "tracker push + decode + smoothing + refinement (600 evaluations a block), masks in memory";
    r.columns = {"second_order", "hits", "frames_per_s", "ms_per_frame", "refine_ms_per_frame", "zeta_before_px", "zeta_after_px"};
    silo::refine_options ro;
    ro.search.max_evaluations = 600;
    const silo::spline_options so{};
    for (const int mode : {0, 1}) {
        silo::tracker_options o;
        o.second_order = mode == 1;
        o.lookup.per_view = true; // silo-track's batch default
        if (o.second_order) o.lookup.hits = o.lookup.min_hits = 30;
        std::vector<std::byte> storage(tracker_t::storage_bytes(bench_w, bench_h, lib.views().size(), n, o));
        auto trk = std::make_unique<tracker_t>();
        std::vector<double> raw, coeffs(silo::spline_coefficient_count(n, d)), smoothed(n * d);
        silo::pipeline::refine_track_report rep;
        bool ok = true;
        double t_refine = 1e30;
        const double s = best_seconds(
            [&] {
                ok = ok && trk->init(lib, dims, bench_w, bench_h, n, storage, o) == silo::tracker_status::ok;
                for (const auto& m : masks) trk->push({m.data(), bench_w, bench_h});
                ok = ok && decoded_poses(*trk, n, raw);
                ok = ok && silo::smooth_poses(raw, n, coeffs, smoothed) == silo::spline_status::ok;
                const double t0 = cpu_now();
                ok = ok && silo::pipeline::refine_track(dims, raw, n, bench_w, bench_h,
                                                   [&](std::size_t f) { return silo::mask_view(masks[f].data(), bench_w, bench_h); }, ro, so, rep);
                t_refine = std::min(t_refine, cpu_now() - t0);
            },
            1, 0);
        if (!ok) {
            r.status = "failed";
            return;
        }
        r.rows.push_back({dbl(o.second_order), dbl(o.lookup.hits), dbl(n) / s, 1e3 * s / dbl(n), 1e3 * t_refine / dbl(n), rep.before, rep.after});
        r.add(std::string(o.second_order ? "second_order" : "first_order") + "_refined_fps", dbl(n) / s, "frames/s");
    }
    r.add("fps", r.rows[0][2], "frames/s");
    r.note = std::string(bench_clip) + " rendered in-process (side view, 150 px, 320 x 240, " + std::to_string(n) +
             " frames); linear lookup; refinement as silo-track --refine --refine-evals 600 (CPU time of one thread, one run)";
}

// Batch tracking with the lookups on 1 and 2 threads (tools/common/batch_lookup.hpp), chain on the
// caller's thread.  Wall time (several threads), best of 3.
void stage_threads(context& c, stage_report& r) {
    std::vector<std::vector<std::uint8_t>> masks;
    if (!clip_for_tracking(c, r, masks)) return;
    const silo::pose_library_view& lib = c.library;
    const std::size_t n = masks.size();
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    using tracker_t = silo::tracker<128>;
    r.table_title = "batch tracking, lookups (observe + linear scan) on N threads, chain + decode on one; wall time";
    r.columns = {"second_order", "threads", "frames_per_s", "ms_per_frame", "speedup", "same_path_as_push"};
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    for (const int mode : {0, 1}) {
        silo::tracker_options o;
        o.second_order = mode == 1;
        o.lookup.per_view = true; // silo-track's batch default
        if (o.second_order) o.lookup.hits = o.lookup.min_hits = 30;
        std::vector<std::byte> storage(tracker_t::storage_bytes(bench_w, bench_h, lib.views().size(), n, o));
        auto trk = std::make_unique<tracker_t>();
        std::vector<std::int32_t> ref(n), path(n);
        if (trk->init(lib, dims, bench_w, bench_h, n, storage, o) != silo::tracker_status::ok) {
            r.status = "failed";
            return;
        }
        for (const auto& m : masks) trk->push({m.data(), bench_w, bench_h});
        trk->decode(ref);
        double one = 0;
        for (const unsigned threads : {1u, 2u}) {
            silo::cli::batch_lookup bl(lib, bench_w, bench_h, threads, 32, trk->lookup_options_used());
            double best = 1e30;
            bool same = true;
            for (int rep = 0; rep < (c.opt.quick ? 1 : 3); ++rep) {
                const double t0 = wall_now();
                trk->init(lib, dims, bench_w, bench_h, n, storage, o);
                silo::cli::track_batch(*trk, bl, n, [&](std::size_t f) { return silo::mask_view(masks[f].data(), bench_w, bench_h); },
                                       [](std::size_t, const silo::tracker_frame_report&) {});
                trk->decode(path);
                best = std::min(best, wall_now() - t0);
                same = same && path == ref;
            }
            if (threads == 1) one = best;
            r.rows.push_back({dbl(o.second_order), dbl(threads), dbl(n) / best, 1e3 * best / dbl(n), one / best, dbl(same)});
            r.add(std::string(o.second_order ? "second_order" : "first_order") + "_threads_" + std::to_string(threads) + "_fps", dbl(n) / best,
                  "frames/s");
            if (!same) r.note += "PATH DIFFERS from tracker::push; ";
        }
    }
    r.note += std::string(bench_clip) + " rendered in-process (side view, 150 px, 320 x 240, " + std::to_string(n) +
              " frames); blocks of 32 frames; wall time includes waiting for a core on a loaded machine (" + std::to_string(hw) +
              " hardware threads)";
}

// --- OpenCV peers (bench/opencv_peers.py), attached to the segment and distance stages ----

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
}

// The peers script: beside the checkout's bench/ when run from the repository root, or
// relative to this executable (<build>/tools/silo-bench -> <source>/bench is unknown, so
// SILO_BENCH_PEERS may name it).
std::string find_peers_script() {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (const char* e = std::getenv("SILO_BENCH_PEERS"); e && *e) return e;
    for (const char* p : {"bench/opencv_peers.py", "../bench/opencv_peers.py", "../../bench/opencv_peers.py"})
        if (fs::is_regular_file(p, ec)) return p;
    return {};
}

// Crude reads of "key": number from the script's one-line JSON.
bool json_number(const std::string& s, const std::string& key, double& out) {
    const std::size_t at = s.find("\"" + key + "\":");
    if (at == std::string::npos) return false;
    out = std::strtod(s.c_str() + at + key.size() + 3, nullptr);
    return true;
}

struct peers_result {
    bool ok = false;
    std::string note, version;
    double mog2_fps = 0, dt_per_s = 0, dt5_per_s = 0;
};

peers_result run_peers(context& c) {
    peers_result p;
    const std::string script = find_peers_script();
    if (script.empty()) {
        p.note = "bench/opencv_peers.py not found (run from the repository root or set SILO_BENCH_PEERS)";
        return p;
    }
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path dir = fs::temp_directory_path() / ("silo-bench-" + std::to_string(::getpid()));
    fs::create_directories(dir, ec);
    {
        std::ofstream f(dir / "frames.rgb", std::ios::binary);
        for (const auto& fr : c.frames) f.write(reinterpret_cast<const char*>(fr.data()), std::streamsize(fr.size()));
        std::ofstream m(dir / "mask.u8", std::ios::binary);
        m.write(reinterpret_cast<const char*>(c.dt_mask.data()), std::streamsize(c.dt_mask.size()));
    }
    // Debian's python3-opencv belongs to Debian's own interpreter; a python3 found first on PATH
    // (pyenv, a venv) may not see it, so Debian's is the fallback.
    std::vector<std::string> pythons;
    if (!c.opt.python.empty()) pythons.push_back(c.opt.python);
    else if (const char* e = std::getenv("SILO_PYTHON"); e && *e) pythons.push_back(e);
    else pythons = {"python3", "/usr/bin/python3"};
    std::string last;
    for (const std::string& py : pythons) {
        const std::string cmd = shell_quote(py) + " " + shell_quote(script) + " --frames " + shell_quote((dir / "frames.rgb").string()) +
                                " --mask " + shell_quote((dir / "mask.u8").string()) + " --width 320 --height 240 --count " +
                                std::to_string(c.frames.size()) + " --repeat " + (c.opt.quick ? "1" : "3") + " 2>/dev/null";
        std::string out;
        if (std::FILE* pipe = ::popen(cmd.c_str(), "r")) {
            char buf[4096];
            std::size_t k;
            while ((k = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, k);
            ::pclose(pipe);
        }
        if (json_number(out, "mog2_fps", p.mog2_fps) && json_number(out, "distance_transform_per_s", p.dt_per_s)) {
            json_number(out, "distance_transform_mask5_per_s", p.dt5_per_s);
            const std::size_t v = out.find("\"opencv\": \"");
            if (v != std::string::npos) p.version = out.substr(v + 11, out.find('"', v + 11) - v - 11);
            p.ok = true;
            p.note = "OpenCV " + p.version + " through " + py + " " + script + ", one thread, same frames and mask";
            break;
        }
        const std::size_t e = out.find("\"error\": \"");
        last = e != std::string::npos ? out.substr(e + 10, out.find('"', e + 10) - e - 10) : py + ": no result";
    }
    fs::remove_all(dir, ec);
    if (!p.ok) p.note = "OpenCV peers skipped: " + last + " (scripts/install-deps.sh --with-bench-peers)";
    return p;
}

// --- the stage table: the extension point ------------------------------------------------

using stage_fn = void (*)(context&, stage_report&);
struct stage_def {
    const char* name;
    const char* what;
    stage_fn run; ///< null: the stage is planned but not written yet (reported as "missing")
};

const std::vector<stage_def>& stage_table() {
    static const std::vector<stage_def> t = {
        {"bandwidth", "sequential memory read (the hardware limit of the scan)", stage_bandwidth},
        {"segment", "background subtraction + graph cut + components, 320 x 240", stage_segment},
        {"distance", "exact Euclidean distance transform, 320 x 240", stage_distance},
        {"describe", "contour + turning angle + border points (describe_silhouette)", stage_describe},
        {"scan", "lookup scan kernels over 10^4..10^6 library views", stage_scan},
        {"viterbi", "Viterbi step, K = 100 candidates", stage_viterbi},
        {"smooth", "spline smoothing of the chosen poses", stage_smooth},
        {"restricted", "restricted search on a rendered walk: views examined, recall of the linear top 50", stage_restricted},
        {"lookup", "rank fusion: bounded memory vs 4 bytes a view, default library and 10x", stage_lookup},
        {"track", "end-to-end tracking frames/s, 320 x 240, refinement off", stage_track},
        {"refine", "end-to-end tracking frames/s with refinement (600 evaluations a block)", stage_refine},
        {"threads", "batch tracking with the lookups on 1 and 2 threads", stage_threads},
    };
    return t;
}

// --- output --------------------------------------------------------------------------------

std::string human(double v, const std::string& unit) {
    char b[64];
    const double a = std::fabs(v);
    if (unit == "B" || unit == "B/s") {
        const char* u[] = {"B", "KB", "MB", "GB", "TB"};
        int k = 0;
        double x = v;
        while (std::fabs(x) >= 1000 && k < 4) {
            x /= 1000;
            ++k;
        }
        std::snprintf(b, sizeof b, "%.3g %s%s", x, u[k], unit == "B/s" ? "/s" : "");
    } else if (unit.empty()) {
        std::snprintf(b, sizeof b, "%.3f", v);
    } else if (a >= 1e6) {
        std::snprintf(b, sizeof b, "%.4g M %s", v / 1e6, unit.c_str());
    } else {
        std::snprintf(b, sizeof b, "%.4g %s", v, unit.c_str());
    }
    return b;
}

std::string cpu_model() {
    std::ifstream f("/proc/cpuinfo");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("model name", 0) == 0) {
            const std::size_t c = line.find(':');
            return c == std::string::npos ? line : line.substr(c + 2);
        }
    return "unknown";
}

struct run_output {
    std::vector<std::pair<const stage_def*, stage_report>> stages;
    double peak_rss = 0, load = 0;
};

void print_text(const context& c, const run_output& o) {
    std::printf("silo-bench: %s, %ld logical CPUs, CPU has %s, scan kernels: turning %s, chamfer %s%s\n", cpu_model().c_str(),
                ::sysconf(_SC_NPROCESSORS_ONLN), silo::to_string(silo::scan_isa_active()), silo::turning_sad_variant(),
                silo::border_chamfer_variant(), c.opt.quick ? ", --quick" : "");
    std::printf("load average (1 min) at start: %.2f; times are CPU time of one thread, best of several runs\n", o.load);
    if (!c.library.empty())
        std::printf("library: %s, %u views (%u poses x %u), %zu bytes\n", c.opt.library.c_str(), c.library.header().view_count,
                    c.library.header().pose_count, c.library.views_per_pose(), c.library_file.size());
    for (const auto& [def, r] : o.stages) {
        std::printf("\n%-10s %s [%s]\n", def->name, def->what, r.status.c_str());
        for (const metric& m : r.metrics) std::printf("  %-34s %s\n", m.key.c_str(), human(m.value, m.unit).c_str());
        if (!r.rows.empty()) {
            const bool scan_units = !r.columns.empty() && r.columns[0] == "views"; // the scan stage's table
            std::printf("  %s\n ", r.table_title.c_str());
            for (const auto& col : r.columns) std::printf(" %26s", col.c_str());
            std::printf("\n");
            for (const auto& row : r.rows) {
                std::printf(" ");
                for (std::size_t i = 0; i < row.size(); ++i)
                    std::printf(" %26s", human(row[i], !scan_units ? "" : i == 0 ? "views" : i == 1 ? "views/s" : i == 2 ? "B/s" : "").c_str());
                std::printf("\n");
            }
        }
        if (!r.note.empty()) std::printf("  (%s)\n", r.note.c_str());
    }
    std::printf("\npeak memory (ru_maxrss): %s\n", human(o.peak_rss, "B").c_str());
}

void print_json(const context& c, const run_output& o) {
    using silo::cli::append_double;
    using silo::cli::append_json_string;
    std::string s = "{\"tool\": \"silo-bench\", \"quick\": ";
    s += c.opt.quick ? "true" : "false";
    s += ", \"machine\": {\"cpu\": ";
    append_json_string(s, cpu_model());
    s += ", \"logical_cpus\": " + std::to_string(::sysconf(_SC_NPROCESSORS_ONLN));
    s += ", \"last_level_cache_bytes\": " + std::to_string(last_level_cache_bytes());
    s += ", \"scan_isa\": ";
    append_json_string(s, silo::to_string(silo::scan_isa_active()));
    s += ", \"turning_kernel\": ";
    append_json_string(s, silo::turning_sad_variant());
    s += ", \"chamfer_kernel\": ";
    append_json_string(s, silo::border_chamfer_variant());
    s += ", \"load_average_1min\": ";
    append_double(s, o.load, 4);
    s += "}, \"library\": ";
    if (c.library.empty()) {
        s += "null";
    } else {
        s += "{\"path\": ";
        append_json_string(s, c.opt.library);
        s += ", \"views\": " + std::to_string(c.library.header().view_count) + ", \"poses\": " +
             std::to_string(c.library.header().pose_count) + ", \"file_bytes\": " + std::to_string(c.library_file.size()) + "}";
    }
    s += ", \"stages\": [";
    bool first = true;
    for (const auto& [def, r] : o.stages) {
        s += first ? "\n  {\"name\": " : ",\n  {\"name\": ";
        first = false;
        append_json_string(s, def->name);
        s += ", \"what\": ";
        append_json_string(s, def->what);
        s += ", \"status\": ";
        append_json_string(s, r.status);
        s += ", \"note\": ";
        append_json_string(s, r.note);
        s += ", \"metrics\": {";
        for (std::size_t i = 0; i < r.metrics.size(); ++i) {
            if (i) s += ", ";
            append_json_string(s, r.metrics[i].key);
            s += ": ";
            append_double(s, r.metrics[i].value, 6);
        }
        s += "}, \"units\": {";
        for (std::size_t i = 0; i < r.metrics.size(); ++i) {
            if (i) s += ", ";
            append_json_string(s, r.metrics[i].key);
            s += ": ";
            append_json_string(s, r.metrics[i].unit);
        }
        s += "}";
        if (!r.rows.empty()) {
            s += ", \"table\": {\"title\": ";
            append_json_string(s, r.table_title);
            s += ", \"columns\": [";
            for (std::size_t i = 0; i < r.columns.size(); ++i) {
                if (i) s += ", ";
                append_json_string(s, r.columns[i]);
            }
            s += "], \"rows\": [";
            for (std::size_t i = 0; i < r.rows.size(); ++i) {
                s += i ? ", [" : "[";
                for (std::size_t j = 0; j < r.rows[i].size(); ++j) {
                    if (j) s += ", ";
                    append_double(s, r.rows[i][j], 6);
                }
                s += "]";
            }
            s += "]}";
        }
        s += "}";
    }
    s += "\n], \"peak_rss_bytes\": ";
    append_double(s, o.peak_rss, 12);
    s += "}\n";
    std::fputs(s.c_str(), stdout);
}

void print_help() {
    std::printf(
        "silo-bench - throughput of every silo stage on one core, beside the memory bandwidth and OpenCV\n\n"
        "Usage:\n"
        "  silo-bench [options]\n\n"
        "Options:\n"
        "  --library LIB.silo   library whose VIEW records the scan replicates to 10^4, 10^5, 10^6 views\n"
        "                       (default: random views); e.g. silo-pack data/mocap -o default.silo\n"
        "  --data DIR           CDnet-style clip for the segmentation stage (a folder with frames/, or any\n"
        "                       silo-segment INPUT of at least 320 x 240; centre-cropped to 320 x 240).\n"
        "                       Default: $SILO_BENCH_DATA, $SILO_SHARED_DIR/data/video/cdnet-pedestrians,\n"
        "                       ../shared/data/video/cdnet-pedestrians; synthetic moving blobs if none\n"
        "  --stage NAME[,NAME]  only these stages (repeatable); --list shows them\n"
        "  --quick              small inputs and few repetitions (seconds, for smoke tests)\n"
        "  --max-views N        largest scan size (default 1000000)\n"
        "  --json               one JSON object on stdout instead of text\n"
        "  --python CMD         interpreter for bench/opencv_peers.py (default: $SILO_PYTHON, else python3,\n"
        "                       then Debian's /usr/bin/python3)\n"
        "  --no-peers           do not run the OpenCV peers\n"
        "  --list               list the stages and exit\n"
        "  -h, --help           this text\n\n"
        "Example (from the repository root):\n"
        "  build/tools/silo-pack data/mocap -o default.silo\n"
        "  build/tools/silo-bench --library default.silo --json > bench.json\n");
}

int parse_args(int argc, char** argv, options& o, bool& list) {
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        auto value = [&](std::string& v) {
            if (i + 1 >= argc) return false;
            v = argv[++i];
            return true;
        };
        std::string v;
        if (s == "--library") {
            if (!value(o.library)) return silo::cli::usage_error(tool, "--library needs a file");
        } else if (s == "--data") {
            if (!value(o.data)) return silo::cli::usage_error(tool, "--data needs a folder");
        } else if (s == "--python") {
            if (!value(o.python)) return silo::cli::usage_error(tool, "--python needs a command");
        } else if (s == "--stage") {
            if (!value(v)) return silo::cli::usage_error(tool, "--stage needs a name");
            std::size_t at = 0;
            while (at <= v.size()) {
                const std::size_t comma = std::min(v.find(',', at), v.size());
                const std::string name = v.substr(at, comma - at);
                const auto& t = stage_table();
                if (std::none_of(t.begin(), t.end(), [&](const stage_def& d) { return name == d.name; }))
                    return silo::cli::usage_error(tool, "unknown stage '" + name + "' (--list shows them)");
                o.stages.push_back(name);
                at = comma + 1;
            }
        } else if (s == "--max-views") {
            if (!value(v)) return silo::cli::usage_error(tool, "--max-views needs a count");
            char* end = nullptr;
            const long long n = std::strtoll(v.c_str(), &end, 10);
            if (!end || *end || n < 1 || n > 100000000) return silo::cli::usage_error(tool, "--max-views: '" + v + "' is not 1..10^8");
            o.max_views = static_cast<std::size_t>(n);
        } else if (s == "--quick") {
            o.quick = true;
        } else if (s == "--json") {
            o.json = true;
        } else if (s == "--no-peers") {
            o.no_peers = true;
        } else if (s == "--list") {
            list = true;
        } else {
            return silo::cli::usage_error(tool, "unknown argument '" + s + "'");
        }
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
    context c;
    bool list = false;
    if (int rc = parse_args(argc, argv, c.opt, list)) return rc;
    if (list) {
        for (const stage_def& d : stage_table()) std::printf("%-10s %s%s\n", d.name, d.what, d.run ? "" : " (not written yet)");
        return 0;
    }
    if (!c.opt.library.empty()) {
        std::string err;
        if (!c.library_file.open(c.opt.library, err)) return silo::cli::fail(tool, err);
        silo::silo_file_view file;
        if (const silo::silo_file_error e = silo::silo_file_view::open(c.library_file.data(), c.library_file.size(), file))
            return silo::cli::fail(tool, silo::io::describe(e, c.opt.library));
        if (const silo::library_error e = silo::pose_library_view::open(file, c.library))
            return silo::cli::fail(tool, silo::io::describe(e, c.opt.library));
    }
    run_output o;
    double loads[1] = {0};
    if (::getloadavg(loads, 1) == 1) o.load = loads[0];
    auto selected = [&](const char* name) {
        return c.opt.stages.empty() || std::find(c.opt.stages.begin(), c.opt.stages.end(), name) != c.opt.stages.end();
    };
    for (const stage_def& d : stage_table()) {
        if (!selected(d.name)) continue;
        stage_report r;
        if (d.run) {
            d.run(c, r);
        } else {
            r.status = "missing";
            r.note = "not written yet: add stage_" + std::string(d.name) + " to stage_table() in tools/silo-bench/main.cpp";
        }
        o.stages.emplace_back(&d, std::move(r));
    }
    // Peers, attached to our figures for the same inputs.
    stage_report* seg = nullptr;
    stage_report* dist = nullptr;
    for (auto& [d, r] : o.stages) {
        if (!std::strcmp(d->name, "segment") && r.status == "ok") seg = &r;
        if (!std::strcmp(d->name, "distance") && r.status == "ok") dist = &r;
    }
    if ((seg || dist) && !c.opt.no_peers) {
        ensure_frames(c);
        ensure_dt_mask(c);
        const peers_result p = run_peers(c);
        for (stage_report* r : {seg, dist}) {
            if (!r) continue;
            r->note += "; " + p.note;
            if (!p.ok) continue;
            if (r == seg) {
                r->add("opencv_mog2_fps", p.mog2_fps, "frames/s");
                r->add("fps_over_mog2", r->find("fps")->value / p.mog2_fps, "");
                r->add("online_fps_over_mog2", r->find("online_fps")->value / p.mog2_fps, "");
            } else {
                r->add("opencv_transforms_per_s", p.dt_per_s, "1/s");
                r->add("opencv_mask5_transforms_per_s", p.dt5_per_s, "1/s");
                r->add("speed_over_opencv", r->find("transforms_per_s")->value / p.dt_per_s, "");
            }
        }
    }
    rusage ru{};
    ::getrusage(RUSAGE_SELF, &ru);
    o.peak_rss = static_cast<double>(ru.ru_maxrss) * 1024.0;
    if (c.opt.json) print_json(c, o);
    else print_text(c, o);
    for (const auto& [d, r] : o.stages)
        if (r.status == "failed") return 1;
    return 0;
}
