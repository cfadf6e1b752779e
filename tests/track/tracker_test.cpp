// Lookup, kinetic jumps and the per-frame tracker on silhouettes rendered from real mocap.
#include "support.hpp"
#include "retargeted_trial.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/body_proportions.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/mirror_pose.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/render_silhouette.hpp"
#include "silo/io/library_builder.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion_retarget.hpp"
#include "silo/library/lookup.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/track/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

namespace {

struct test_library {
    silo::io::library_build_options options;
    silo::io::built_library built;
    std::vector<unsigned char> bytes;
    silo::silo_file_view file;
    silo::pose_library_view view;
};

// 09_06 (a run), 12 azimuths, 96 px renders: small enough to build in a second.
const test_library& library_09_06() {
    static const std::unique_ptr<test_library> s = [] {
        auto r = std::make_unique<test_library>();
        r->options.azimuth_count = 12;
        r->options.prune_threshold_m = 0.05;
        r->options.render_height_px = 96;
        r->options.threads = 2;
        std::string err;
        const std::string f = (silo::test::source_dir() / "data/mocap/asf-amc/09/09_06.amc").string();
        REQUIRE_MESSAGE(silo::io::build_library({f}, r->options, r->built, err), err);
        r->bytes = silo::io::serialize_library(r->built, r->options);
        REQUIRE_FALSE(silo::silo_file_view::open(r->bytes.data(), r->bytes.size(), r->file));
        REQUIRE_FALSE(silo::pose_library_view::open(r->file, r->view));
        return r;
    }();
    return *s;
}

// Render a camera-relative pose (front camera, its own image mapping) into a w x h mask.
std::vector<std::uint8_t> render_pose(const silo::pose_vector& q, int w, int h) {
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    silo::body_pose_frames fk;
    silo::forward_kinematics(dims, q, fk);
    std::array<silo::part_shape, silo::body_part_count> shapes;
    silo::body_part_shapes(dims, fk, shapes, silo::body_shape::normal);
    const silo::ortho_camera cam{0.0, 0.0, q[silo::index(silo::pose_parameter::image_scale)],
                                 q[silo::index(silo::pose_parameter::image_tx)], q[silo::index(silo::pose_parameter::image_ty)]};
    std::vector<std::uint8_t> mask(std::size_t(w) * h, 0);
    silo::render_silhouette(shapes, cam, {mask.data(), w, h});
    return mask;
}

std::array<Eigen::Vector3d, silo::point_count> image_points(const silo::pose_vector& q) {
    silo::body_pose_frames fk;
    silo::forward_kinematics(silo::standard_body_dimensions(), q, fk);
    std::array<Eigen::Vector3d, silo::point_count> out;
    const double s = q[silo::index(silo::pose_parameter::image_scale)];
    for (std::size_t k = 0; k < silo::point_count; ++k)
        out[k] = {q[silo::index(silo::pose_parameter::image_tx)] + s * fk.points[k].x(),
                  q[silo::index(silo::pose_parameter::image_ty)] - s * fk.points[k].y(), -s * fk.points[k].z()};
    return out;
}

} // namespace

TEST_CASE("kinetic jump: every point keeps its image position under its left-right partner, depth reflected") {
    const test_library& lib = library_09_06();
    std::mt19937 rng(3);
    for (int t = 0; t < 40; ++t) {
        silo::track_candidate c;
        c.view = std::uint32_t(rng() % lib.view.views().size());
        c.scale = 90.f;
        c.tx = 160.f;
        c.ty = 120.f;
        const silo::pose_vector q = silo::candidate_pose(lib.view, c);
        const auto a = image_points(q), b = image_points(silo::kinetic_jump(q));
        for (std::size_t k = 0; k < silo::point_count; ++k) {
            const auto m = silo::index(silo::mirror(static_cast<silo::point_of_interest>(k)));
            CAPTURE(k);
            CHECK(b[m].x() == doctest::Approx(a[k].x()).epsilon(1e-9));
            CHECK(b[m].y() == doctest::Approx(a[k].y()).epsilon(1e-9));
            CHECK(b[m].z() == doctest::Approx(-a[k].z()).epsilon(1e-9).scale(1.0));
        }
        // And the rendered silhouettes agree pixel for pixel (up to rounding at the border).
        const auto ma = render_pose(q, 320, 240), mb = render_pose(silo::kinetic_jump(q), 320, 240);
        std::size_t differ = 0, fg = 0;
        for (std::size_t i = 0; i < ma.size(); ++i) {
            differ += (ma[i] != 0) != (mb[i] != 0);
            fg += ma[i] != 0;
        }
        CHECK(differ <= fg / 200 + 2);
    }
}

TEST_CASE("lookup: ranks by counting equal a brute-force ranking, and a library view finds itself") {
    const test_library& lib = library_09_06();
    const auto views = lib.view.views();
    const int w = 320, h = 240;
    std::vector<std::byte> ows(silo::observe_workspace_bytes(w, h)), lws(silo::lookup_workspace_bytes(views.size()));
    auto obs = std::make_unique<silo::observed_silhouette>();
    std::mt19937 rng(11);
    int found_first = 0, trials = 0;
    for (int t = 0; t < 20; ++t) {
        // A library view re-rendered at another size (150 px figure) and place.
        silo::track_candidate c;
        c.view = std::uint32_t(rng() % views.size());
        c.scale = 150.f / 1.75f;
        c.tx = 140.f + float(rng() % 40);
        c.ty = 115.f + float(rng() % 10);
        const silo::pose_vector q = silo::candidate_pose(lib.view, c);
        const auto mask = render_pose(q, w, h);
        REQUIRE(silo::observe_silhouette({mask.data(), w, h}, ows, *obs) == silo::describe_status::ok);
        std::vector<silo::lookup_hit> hits(20);
        silo::lookup_options o;
        o.hits = o.min_hits = 20;
        const std::size_t n = silo::lookup_scan(*obs, views, lws, hits, o);
        REQUIRE(n == 20);

        // Brute force: both scores per view, ranks by sorting, then the k smallest rank sums.
        std::vector<std::uint16_t> st(views.size()), sc(views.size());
        silo::turning_sad_batch(views.data(), views.size(), obs->descriptor.turning, st.data());
        silo::border_chamfer_batch(views.data(), views.size(), obs->grid, sc.data());
        std::vector<silo::lookup_hit> all(views.size());
        for (std::size_t v = 0; v < views.size(); ++v) {
            std::uint32_t rt = 0, rc = 0;
            for (std::size_t u = 0; u < views.size(); ++u) {
                rt += st[u] < st[v];
                rc += sc[u] < sc[v];
            }
            all[v] = {std::uint32_t(v), rt + rc, st[v], sc[v]};
        }
        std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
            if (a.rank_sum != b.rank_sum) return a.rank_sum < b.rank_sum;
            if (unsigned(a.turning) + a.chamfer != unsigned(b.turning) + b.chamfer)
                return unsigned(a.turning) + a.chamfer < unsigned(b.turning) + b.chamfer;
            return a.view < b.view;
        });
        for (std::size_t i = 0; i < n; ++i) {
            CAPTURE(i);
            CHECK(hits[i].view == all[i].view);
            CHECK(hits[i].rank_sum == all[i].rank_sum);
        }
        ++trials;
        if (hits[0].view == c.view) {
            ++found_first;
            // Placing the hit recovers the image mapping.
            const silo::track_candidate p = silo::place_view(lib.view, hits[0].view, obs->frame);
            CHECK(std::fabs(p.tx - c.tx) < 2.0f);
            CHECK(std::fabs(p.ty - c.ty) < 2.0f);
            CHECK(std::fabs(p.scale / c.scale - 1.0f) < 0.03f);
        }
        const bool in_top5 = std::any_of(hits.begin(), hits.begin() + 5, [&](const auto& x) { return x.view == c.view; });
        CHECK(in_top5);
    }
    CHECK(found_first >= trials * 3 / 4);
}

TEST_CASE("lookup: the bounded-memory scan equals the per-view scan, also when small heaps force the fallback") {
    // lookup_scan keeps the 4096 smallest scores of each measure; with heaps of 128 or 512 views this
    // library's ranks overflow them on most frames, so the fallback (bin histograms, then exact
    // counts by chunks) runs and must give the same hits as storing every view's scores.
    const test_library& lib = library_09_06();
    const auto views = lib.view.views();
    const int w = 320, h = 240;
    REQUIRE(views.size() > 600);
    std::vector<std::byte> ows(silo::observe_workspace_bytes(w, h)), pws(silo::lookup_per_view_workspace_bytes(views.size()));
    auto obs = std::make_unique<silo::observed_silhouette>();
    std::mt19937 rng(5);
    int fallbacks = 0, fast = 0;
    for (int t = 0; t < 6; ++t) {
        silo::track_candidate c;
        c.view = std::uint32_t(rng() % views.size());
        c.scale = (90.f + float(rng() % 80)) / 1.75f;
        c.tx = 140.f + float(rng() % 40);
        c.ty = 115.f + float(rng() % 10);
        auto mask = render_pose(silo::candidate_pose(lib.view, c), w, h);
        if (t % 3 == 2) // a ragged silhouette: far from every view, so ranks spread
            for (std::size_t i = 0; i < mask.size(); ++i)
                if (rng() % 9 == 0) mask[i] = 255;
        if (silo::observe_silhouette({mask.data(), w, h}, ows, *obs) != silo::describe_status::ok) continue;
        // Whole library and a few ranges (as the restricted search scans).
        const silo::view_range some[3] = {{5, 300}, {900, 250}, {std::uint32_t(views.size()) - 100, 400}};
        for (const bool ranged : {false, true}) {
            const silo::view_range all{0, std::uint32_t(views.size())};
            const std::span<const silo::view_range> ranges = ranged ? std::span<const silo::view_range>(some) : std::span<const silo::view_range>(&all, 1);
            for (const std::size_t k : {std::size_t(1), std::size_t(20), std::size_t(50), std::size_t(200)}) {
                silo::lookup_options o;
                o.hits = o.min_hits = k;
                if (k == 50) {
                    o.min_hits = 10;
                    o.max_rank_fraction = 0.02;
                }
                std::vector<silo::lookup_hit> ref(k), got(k);
                const std::size_t nr = silo::lookup_scan_per_view(*obs, views, ranges, pws, ref, o);
                REQUIRE(nr > 0);
                for (const std::size_t heap : {std::size_t(128), std::size_t(512), silo::lookup_heap_views}) {
                    CAPTURE(t);
                    CAPTURE(ranged);
                    CAPTURE(k);
                    CAPTURE(heap);
                    std::vector<std::byte> ws(silo::detail::lookup_bounded_bytes(heap));
                    std::uint32_t passes = 0;
                    const std::size_t n = silo::detail::lookup_scan_bounded(*obs, views, ranges, ws, got, o, heap, &passes);
                    REQUIRE(n == nr);
                    for (std::size_t i = 0; i < n; ++i) {
                        CAPTURE(i);
                        CHECK(got[i].view == ref[i].view);
                        CHECK(got[i].rank_sum == ref[i].rank_sum);
                        CHECK(got[i].turning == ref[i].turning);
                        CHECK(got[i].chamfer == ref[i].chamfer);
                    }
                    (passes > 1 ? fallbacks : fast) += 1;
                }
            }
        }
    }
    CHECK(fallbacks > 10); // both paths ran
    CHECK(fast > 10);
    // The default workspace does not depend on the library's size.
    CHECK(silo::lookup_workspace_bytes(silo::lookup_heap_views) == silo::lookup_workspace_bytes(10000000));
    CHECK(silo::lookup_workspace_bytes(10000000) < 64 * 1024);
    CHECK(silo::lookup_workspace_bytes(1000) < silo::lookup_workspace_bytes(10000000));
}

TEST_CASE("lookup: the chamfer grid built in place equals the exact distance transform of the marked border") {
    std::mt19937 rng(3);
    constexpr int side = int(silo::chamfer_grid_side);
    std::vector<std::uint8_t> grid(silo::chamfer_grid_bytes), seeds(silo::chamfer_grid_bytes);
    std::vector<float> dist(silo::chamfer_grid_bytes);
    std::vector<std::byte> ws(silo::chamfer_grid_workspace_bytes), dws(silo::distance_transform_workspace_bytes(side, side));
    for (int t = 0; t < 8; ++t) {
        std::fill(seeds.begin(), seeds.end(), std::uint8_t(0));
        const int count = t == 0 ? 0 : t == 1 ? 1 : int(rng() % 3000);
        for (int i = 0; i < count; ++i) seeds[rng() % seeds.size()] = 1;
        if (t == 2) // one seed in a corner: distances up to 360, clamped at 255
            seeds[0] = 1;
        grid = seeds;
        REQUIRE(silo::chamfer_grid_distances(grid.data(), ws));
        REQUIRE(silo::distance_transform(silo::mask_view(seeds.data(), side, side), dws, silo::mutable_float_view(dist.data(), side, side)) ==
                silo::dt_status::ok);
        std::size_t differ = 0;
        for (std::size_t i = 0; i < grid.size(); ++i) {
            const float d = dist[i];
            const std::uint8_t want = d >= 255.0f ? std::uint8_t(255) : static_cast<std::uint8_t>(std::lround(d));
            differ += grid[i] != want;
        }
        CAPTURE(t);
        CHECK(differ == 0);
    }
    CHECK_FALSE(silo::chamfer_grid_distances(grid.data(), std::span<std::byte>(ws).first(100)));
}

TEST_CASE("tracker: a clip of the library's own trial is tracked to within a few pixels") {
    const test_library& lib = library_09_06();
    // The run 09_06 retargeted, every 4th frame, seen from azimuth 30 deg (one of the 12 views).
    const std::vector<silo::pose_vector> poses = silo::test::retargeted_trial("data/mocap/asf-amc/09/09_06.amc");
    const int w = 320, h = 240;
    const double az = 30.0 * std::numbers::pi / 180.0;
    std::vector<silo::pose_vector> truth;
    for (std::size_t i = 0; i < poses.size(); i += 4) {
        silo::pose_vector q = poses[i];
        q[silo::index(silo::pose_parameter::torso_yaw)] -= az;
        q[silo::index(silo::pose_parameter::image_tx)] = 160;
        q[silo::index(silo::pose_parameter::image_ty)] = 120;
        q[silo::index(silo::pose_parameter::image_scale)] = 140.0 / 1.75;
        truth.push_back(q);
    }
    const std::size_t n = truth.size();
    REQUIRE(n > 20);
    using tracker_t = silo::tracker<128>;
    silo::tracker_options o;
    std::vector<std::byte> storage(tracker_t::storage_bytes(w, h, lib.view.views().size(), n, o));
    auto trk = std::make_unique<tracker_t>();
    REQUIRE(trk->init(lib.view, silo::standard_body_dimensions(), w, h, n, storage, o) == silo::tracker_status::ok);
    std::vector<std::uint8_t> empty(std::size_t(w) * h, 0);
    for (std::size_t i = 0; i < n; ++i) {
        // Frame 5 has nobody in it: it must be skipped and filled in.
        const auto mask = i == 5 ? empty : render_pose(truth[i], w, h);
        const auto r = trk->push({mask.data(), w, h});
        CHECK(r.status == (i == 5 ? silo::tracker_status::skipped : silo::tracker_status::ok));
    }
    std::vector<std::int32_t> path(n);
    REQUIRE(trk->decode(path) == n);
    CHECK(path[5] == silo::viterbi_skipped);
    std::vector<double> raw(n * silo::pose_parameter_count), smooth(raw.size());
    for (std::size_t i = 0; i < n; ++i)
        if (path[i] != silo::viterbi_skipped) {
            const auto q = trk->pose(i, path[i]);
            for (std::size_t j = 0; j < silo::pose_parameter_count; ++j) raw[i * silo::pose_parameter_count + j] = q[int(j)];
        }
    silo::fill_skipped_poses(path, raw);
    std::vector<double> coeffs(silo::spline_coefficient_count(n, silo::pose_parameter_count));
    REQUIRE(silo::smooth_poses(raw, n, coeffs, smooth) == silo::spline_status::ok);
    // Image-plane error of the 20 points, allowing the clip's kinetic jump (same silhouettes).
    double e_direct = 0, e_mirror = 0;
    for (std::size_t i = 0; i < n; ++i) {
        silo::pose_vector q;
        for (std::size_t j = 0; j < silo::pose_parameter_count; ++j) q[int(j)] = smooth[i * silo::pose_parameter_count + j];
        const auto a = image_points(q), b = image_points(truth[i]);
        for (std::size_t k = 0; k < silo::point_count; ++k) {
            const auto mk = silo::index(silo::mirror(static_cast<silo::point_of_interest>(k)));
            e_direct += (a[k] - b[k]).head<2>().squaredNorm();
            e_mirror += (a[mk] - b[k]).head<2>().squaredNorm();
        }
    }
    const double rms = std::sqrt(std::min(e_direct, e_mirror) / double(n * silo::point_count) / 2.0);
    MESSAGE("09_06 in-library RMS per image axis: " << rms << " px over " << n << " frames");
    CHECK(rms < 4.0);
}

TEST_CASE("tracker: push_looked_up with lookups done elsewhere (as batch_lookup's threads do) chains the same path as push") {
    const test_library& lib = library_09_06();
    const std::vector<silo::pose_vector> poses = silo::test::retargeted_trial("data/eval/mocap/asf-amc/16/16_15.amc");
    const int w = 320, h = 240;
    std::vector<std::vector<std::uint8_t>> masks;
    for (std::size_t i = 0; i < poses.size() && masks.size() < 30; i += 4) {
        silo::pose_vector q = poses[i];
        q[silo::index(silo::pose_parameter::torso_yaw)] = 1.2;
        q[silo::index(silo::pose_parameter::image_tx)] = 160;
        q[silo::index(silo::pose_parameter::image_ty)] = 120;
        q[silo::index(silo::pose_parameter::image_scale)] = 140.0 / 1.75;
        masks.push_back(masks.size() == 7 ? std::vector<std::uint8_t>(std::size_t(w) * h, 0) : render_pose(q, w, h));
    }
    const std::size_t n = masks.size();
    using tracker_t = silo::tracker<128>;
    for (const bool second : {false, true}) {
        CAPTURE(second);
        silo::tracker_options o;
        o.second_order = second;
        if (second) o.lookup.hits = o.lookup.min_hits = 20;
        std::vector<std::byte> storage(tracker_t::storage_bytes(w, h, lib.view.views().size(), n, o));
        auto a = std::make_unique<tracker_t>(), b = std::make_unique<tracker_t>();
        REQUIRE(a->init(lib.view, silo::standard_body_dimensions(), w, h, n, storage, o) == silo::tracker_status::ok);
        std::vector<std::int32_t> pa(n), pb(n);
        std::vector<silo::tracker_frame_report> ra;
        for (const auto& mk : masks) ra.push_back(a->push({mk.data(), w, h}));
        REQUIRE(a->decode(pa) == n);
        std::vector<std::byte> storage2(storage.size());
        REQUIRE(b->init(lib.view, silo::standard_body_dimensions(), w, h, n, storage2, o) == silo::tracker_status::ok);
        std::vector<std::byte> ows(silo::observe_workspace_bytes(w, h)), lws(silo::lookup_workspace_bytes(lib.view.views().size()));
        auto obs = std::make_unique<silo::observed_silhouette>();
        const silo::lookup_options lo = b->lookup_options_used();
        for (std::size_t f = 0; f < n; ++f) {
            std::vector<silo::lookup_hit> hits(lo.hits);
            const auto ds = silo::observe_silhouette({masks[f].data(), w, h}, ows, *obs);
            hits.resize(ds == silo::describe_status::ok ? silo::lookup_scan(*obs, lib.view.views(), lws, hits, lo) : 0);
            const auto r = b->push_looked_up(ds, *obs, hits, std::uint32_t(lib.view.views().size()));
            CHECK(r.status == ra[f].status);
            CHECK(r.candidates == ra[f].candidates);
        }
        REQUIRE(b->decode(pb) == n);
        CHECK(pa == pb);
        CHECK(pa[7] == silo::viterbi_skipped);
    }
}

TEST_CASE("tracker: with a body, the best `placed` hits by the library view's zeta are laid on, ranked again from the "
          "chamfer sums the first pass's candidates keep") {
    const test_library& lib = library_09_06();
    const std::vector<silo::pose_vector> poses = silo::test::retargeted_trial("data/eval/mocap/asf-amc/16/16_15.amc");
    const int w = 320, h = 240;
    std::vector<std::vector<std::uint8_t>> masks;
    for (std::size_t i = 0; i < poses.size() && masks.size() < 12; i += 6) {
        silo::pose_vector q = poses[i];
        q[silo::index(silo::pose_parameter::torso_yaw)] = 1.2;
        q[silo::index(silo::pose_parameter::image_tx)] = 160;
        q[silo::index(silo::pose_parameter::image_ty)] = 120;
        q[silo::index(silo::pose_parameter::image_scale)] = 140.0 / 1.75;
        masks.push_back(render_pose(q, w, h));
    }
    const std::size_t n = masks.size();
    using tracker_t = silo::tracker<128>;
    silo::tracker_options o;
    o.lookup.hits = o.lookup.min_hits = 30;
    std::vector<std::byte> storage(tracker_t::storage_bytes(w, h, lib.view.views().size(), n, o));
    auto first = std::make_unique<tracker_t>();
    REQUIRE(first->init(lib.view, silo::standard_body_dimensions(), w, h, n, storage, o) == silo::tracker_status::ok);
    std::vector<silo::tracker_frame_report> rep;
    for (const auto& mk : masks) rep.push_back(first->push({mk.data(), w, h}));
    const silo::body_dimensions body = silo::make_body_dimensions(silo::mocap_convention_proportions());
    std::vector<std::byte> ows(silo::observe_workspace_bytes(w, h));
    auto obs = std::make_unique<silo::observed_silhouette>();
    for (const std::size_t placed : {std::size_t{10}, std::size_t{0}}) {
        CAPTURE(placed);
        std::vector<std::byte> storage2(storage.size());
        auto second = std::make_unique<tracker_t>();
        REQUIRE(second->init(lib.view, silo::standard_body_dimensions(), w, h, n, storage2, o) == silo::tracker_status::ok);
        second->use_body(body, silo::body_shape::normal, {}, 0, placed);
        for (std::size_t f = 0; f < n; ++f) {
            REQUIRE(rep[f].status == silo::tracker_status::ok);
            std::vector<silo::lookup_hit> hits;
            std::vector<std::pair<float, std::uint32_t>> by_zeta; // the first pass's library zeta of each hit
            for (std::uint32_t c = 0; c < rep[f].candidates; ++c) {
                const silo::track_candidate& tc = first->candidate(f, std::int32_t(c));
                if (tc.jump) continue;
                silo::lookup_hit hit;
                hit.view = tc.view;
                hit.chamfer = tc.chamfer;
                hits.push_back(hit);
                by_zeta.push_back({tc.zeta, tc.view});
            }
            REQUIRE(hits.size() == 30);
            const auto ds = silo::observe_silhouette({masks[f].data(), w, h}, ows, *obs);
            const auto r = second->push_looked_up(ds, *obs, hits, std::uint32_t(lib.view.views().size()));
            const std::size_t want = placed ? placed : hits.size();
            CHECK(r.hits == want);
            std::stable_sort(by_zeta.begin(), by_zeta.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
            std::vector<std::uint32_t> expected, got;
            for (std::size_t i = 0; i < want; ++i) expected.push_back(by_zeta[i].second);
            for (std::uint32_t c = 0; c < r.candidates; ++c)
                if (!second->candidate(f, std::int32_t(c)).jump) got.push_back(second->candidate(f, std::int32_t(c)).view);
            std::sort(expected.begin(), expected.end());
            std::sort(got.begin(), got.end());
            CHECK(got == expected);
        }
    }
}
