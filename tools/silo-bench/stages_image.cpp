// silo-bench's stages on images: memory bandwidth, segmentation, distance transform and
// contour + descriptor, on CDnet frames cropped to 320 x 240 or synthetic moving blobs.
#include "bench.hpp"

#include "silo/features/distance_transform.hpp"
#include "silo/features/silhouette_descriptor.hpp"
#include "silo/io/frame_source.hpp"
#include "silo/segment/background_model.hpp"
#include "silo/segment/foreground.hpp"
#include "silo/segment/online_background.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>

#include <sys/wait.h>
#include <unistd.h>

namespace silo::bench {

namespace {

// --- bandwidth ------------------------------------------------------------------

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

silo::rgb_view rgb_of(const std::vector<std::uint8_t>& f) {
    return {reinterpret_cast<const silo::rgb8*>(f.data()), bench_w, bench_h};
}

} // namespace

std::size_t last_level_cache_bytes() {
    long l3 = ::sysconf(_SC_LEVEL3_CACHE_SIZE);
    if (l3 <= 0) l3 = ::sysconf(_SC_LEVEL2_CACHE_SIZE);
    return l3 > 0 ? static_cast<std::size_t>(l3) : std::size_t{32} << 20;
}

double bandwidth(context& c) {
    if (c.bandwidth <= 0) c.bandwidth = measure_bandwidth(c.opt, nullptr);
    return c.bandwidth;
}

void stage_bandwidth(context& c, stage_report& r) { c.bandwidth = measure_bandwidth(c.opt, &r); }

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

} // namespace silo::bench
