// silo-bench's stages on a rendered walk (bench_clip): the restricted search against the
// linear scan, and the lookup's bounded rank fusion against the first version.
#include "bench.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/render_silhouette.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion_retarget.hpp"
#include "silo/library/restricted_lookup.hpp"
#include "silo/track/tracker.hpp"

#include <memory>
#include <numbers>

namespace silo::bench {

namespace {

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

} // namespace

// --- tracking a rendered clip: restricted search and end-to-end -------------------------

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

} // namespace silo::bench
