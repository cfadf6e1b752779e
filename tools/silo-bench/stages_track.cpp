// silo-bench's end-to-end stages on the rendered walk (bench_clip): tracking with the chain
// and lookup options, with refinement, and the batch lookups on 1 and 2 threads.
#include "bench.hpp"

#include "common/batch_lookup.hpp"
#include "silo/pipeline/refine_track.hpp"

#include "silo/track/spline_smooth.hpp"
#include "silo/track/tracker.hpp"

#include <memory>
#include <thread>

namespace silo::bench {

namespace {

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

} // namespace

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

} // namespace silo::bench
