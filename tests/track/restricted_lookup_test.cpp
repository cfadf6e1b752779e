// Restricted lookup (pool A near the last frame's hits, pool B the whole library): it equals the
// linear scan when pool A covers the library, and keeps most of the linear top 50 on a rendered
// walk that is not in the library while scoring a fraction of the views.
#include "support.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/render_silhouette.hpp"
#include "silo/io/library_builder.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion_retarget.hpp"
#include "silo/library/lookup.hpp"
#include "silo/library/restricted_lookup.hpp"

#include <algorithm>
#include <memory>
#include <numbers>
#include <vector>

namespace {

struct built {
    silo::io::library_build_options options;
    silo::io::built_library lib;
    std::vector<unsigned char> bytes;
    silo::silo_file_view file;
    silo::pose_library_view view;
};

std::unique_ptr<built> build(const std::string& mocap, double prune_m, unsigned k, double radius_m, int azimuths) {
    auto r = std::make_unique<built>();
    r->options.azimuth_count = azimuths;
    r->options.prune_threshold_m = prune_m;
    r->options.render_height_px = 96;
    r->options.threads = 2;
    r->options.neighbours = k;
    r->options.neighbour_threshold_m = radius_m;
    std::string err;
    REQUIRE_MESSAGE(silo::io::build_library({(silo::test::source_dir() / mocap).string()}, r->options, r->lib, err), err);
    r->bytes = silo::io::serialize_library(r->lib, r->options);
    REQUIRE_FALSE(silo::silo_file_view::open(r->bytes.data(), r->bytes.size(), r->file));
    const silo::library_error e = silo::pose_library_view::open(r->file, r->view);
    REQUIRE_MESSAGE(!e, e.message);
    return r;
}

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

// A trial retargeted onto the standard figure, every `step`th frame, turned to azimuth `az_deg`.
std::vector<silo::pose_vector> clip(const std::string& mocap, std::size_t step, std::size_t frames, double az_deg) {
    silo::io::motion m;
    REQUIRE(silo::io::read_mocap_file((silo::test::source_dir() / mocap).string(), m, {}));
    silo::io::mocap_landmark_map map;
    std::string err;
    REQUIRE(silo::io::map_landmarks(m, map, err));
    std::vector<silo::landmark_set> lms;
    silo::io::motion_landmarks(m, map, lms);
    std::vector<silo::pose_vector> poses, out;
    silo::io::retarget_frames(silo::standard_body_dimensions(), lms, poses);
    for (std::size_t i = 0; i < poses.size() && out.size() < frames; i += step) {
        silo::pose_vector q = poses[i];
        q[silo::index(silo::pose_parameter::torso_yaw)] = az_deg * std::numbers::pi / 180.0; // a fixed heading
        q[silo::index(silo::pose_parameter::image_tx)] = 160;
        q[silo::index(silo::pose_parameter::image_ty)] = 120;
        q[silo::index(silo::pose_parameter::image_scale)] = 150.0 / 1.75;
        out.push_back(q);
    }
    return out;
}

struct observer {
    int w = 320, h = 240;
    std::vector<std::byte> ws = std::vector<std::byte>(silo::observe_workspace_bytes(320, 240));
    std::unique_ptr<silo::observed_silhouette> obs = std::make_unique<silo::observed_silhouette>();
    bool observe(const silo::pose_vector& q) {
        const auto mask = render_pose(q, w, h);
        return silo::observe_silhouette({mask.data(), w, h}, ws, *obs) == silo::describe_status::ok;
    }
};

bool same_hits(const std::vector<silo::lookup_hit>& a, const std::vector<silo::lookup_hit>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i].view != b[i].view || a[i].rank_sum != b[i].rank_sum || a[i].turning != b[i].turning || a[i].chamfer != b[i].chamfer)
            return false;
    return true;
}

} // namespace

TEST_CASE("restricted lookup: a pool A that covers the library gives exactly the linear scan's hits") {
    // Every pose neighbours every other (K >= poses - 1, huge radius); +-6 of 12 azimuths reach all.
    const auto b = build("data/mocap/asf-amc/09/09_06.amc", 0.15, 256, 100.0, 12);
    const silo::pose_library_view& lib = b->view;
    REQUIRE(lib.poses().size() <= 257);
    REQUIRE(lib.neighbours().max_neighbours() == 256);
    for (std::size_t p = 0; p < lib.poses().size(); ++p) REQUIRE(lib.neighbours().of(p).size() == lib.poses().size() - 1);
    silo::restricted_lookup_options ro;
    ro.enabled = true;
    ro.full_scan_every = 0;
    ro.poor_match_ratio = 0;
    ro.azimuth_steps = 6;
    const std::size_t k = 50;
    std::vector<std::byte> storage(silo::restricted_lookup_storage_bytes(lib.views().size(), k, 256, ro));
    silo::restricted_lookup rl;
    REQUIRE(rl.init(lib, k, storage, ro));
    CHECK(rl.azimuths_per_ring() == 12);
    std::vector<std::byte> ws(silo::lookup_workspace_bytes(lib.views().size()));
    const auto frames = clip("data/eval/mocap/asf-amc/16/16_15.amc", 8, 6, 70.0);
    observer ob;
    for (std::size_t f = 0; f < frames.size(); ++f) {
        CAPTURE(f);
        REQUIRE(ob.observe(frames[f]));
        silo::lookup_options lo;
        std::vector<silo::lookup_hit> linear(k), restricted(k);
        linear.resize(silo::lookup_scan(*ob.obs, lib.views(), ws, linear, lo));
        silo::restricted_lookup_report r;
        restricted.resize(rl.search(*ob.obs, ws, restricted, lo, &r));
        CHECK(r.full_scan == (f == 0)); // the first frame has nothing to start from
        CHECK(r.examined == lib.views().size());
        if (f) CHECK(r.pool_a_views == lib.views().size());
        CHECK(same_hits(linear, restricted));
    }
    // A pool of one view's pose at one azimuth +-6: its 12 views as one range.
    const std::uint32_t seed = 5;
    const auto pool = rl.pool_of({&seed, 1});
    std::size_t views = 0;
    for (const auto& r : pool) views += r.count;
    CHECK(views == lib.views().size()); // and all the neighbours' views: the whole library
    CHECK(pool.size() == 1);
}

TEST_CASE("restricted lookup: on a walk not in the library it keeps most of the linear top 50 from a fraction of the views") {
    const auto b = build("data/mocap/asf-amc/02/02_01.amc", 0.03, 16, 0.10, 36);
    const silo::pose_library_view& lib = b->view;
    REQUIRE_FALSE(lib.neighbours().empty());
    silo::restricted_lookup_options ro;
    ro.enabled = true;
    ro.full_scan_every = 0; // pool B only to start and to recover
    const std::size_t k = 50;
    std::vector<std::byte> storage(silo::restricted_lookup_storage_bytes(lib.views().size(), k, 16, ro));
    silo::restricted_lookup rl;
    REQUIRE(rl.init(lib, k, storage, ro));
    std::vector<std::byte> ws(silo::lookup_workspace_bytes(lib.views().size()));
    // The held-out walk 16_15 at 30 frames/s, seen from the side.
    const auto frames = clip("data/eval/mocap/asf-amc/16/16_15.amc", 4, 60, 90.0);
    observer ob;
    double recall_sum = 0, worst = 1, examined = 0;
    std::size_t counted = 0, full = 0;
    for (std::size_t f = 0; f < frames.size(); ++f) {
        REQUIRE(ob.observe(frames[f]));
        silo::lookup_options lo;
        std::vector<silo::lookup_hit> linear(k), restricted(k);
        linear.resize(silo::lookup_scan(*ob.obs, lib.views(), ws, linear, lo));
        silo::restricted_lookup_report r;
        restricted.resize(rl.search(*ob.obs, ws, restricted, lo, &r));
        full += r.full_scan;
        examined += double(r.examined) / double(lib.views().size());
        if (f == 0) continue;
        std::size_t common = 0;
        for (const auto& h : restricted)
            common += std::any_of(linear.begin(), linear.end(), [&](const silo::lookup_hit& l) { return l.view == h.view; });
        const double recall = double(common) / double(linear.size());
        recall_sum += recall;
        worst = std::min(worst, recall);
        ++counted;
    }
    const double mean = recall_sum / double(counted);
    MESSAGE("16_15 against 02_01 (" << lib.poses().size() << " poses, " << lib.views().size() << " views): recall of the linear "
            << "top 50 mean " << mean << ", worst " << worst << "; views examined " << examined / double(frames.size())
            << " of the library per frame; " << full << " full scans in " << frames.size() << " frames");
    CHECK(mean >= 0.8);
    CHECK(examined / double(frames.size()) <= 0.35);
}

TEST_CASE("restricted lookup: seeds from the pool's best seed_hits reach further than from the k returned") {
    const auto b = build("data/mocap/asf-amc/02/02_01.amc", 0.03, 32, 0.15, 36);
    const silo::pose_library_view& lib = b->view;
    const std::size_t k = 50;
    std::vector<std::byte> ws(silo::lookup_workspace_bytes(lib.views().size()));
    const auto frames = clip("data/eval/mocap/asf-amc/16/16_15.amc", 4, 40, 90.0);
    double recall[2] = {}, examined[2] = {};
    for (int i = 0; i < 2; ++i) {
        silo::restricted_lookup_options ro;
        ro.enabled = true;
        ro.seed_hits = i == 0 ? 50 : 200;
        std::vector<std::byte> storage(silo::restricted_lookup_storage_bytes(lib.views().size(), k, 32, ro));
        silo::restricted_lookup rl;
        REQUIRE(rl.init(lib, k, storage, ro));
        observer ob;
        for (std::size_t f = 0; f < frames.size(); ++f) {
            REQUIRE(ob.observe(frames[f]));
            silo::lookup_options lo;
            std::vector<silo::lookup_hit> linear(k), restricted(k);
            linear.resize(silo::lookup_scan(*ob.obs, lib.views(), ws, linear, lo));
            silo::restricted_lookup_report r;
            restricted.resize(rl.search(*ob.obs, ws, restricted, lo, &r));
            REQUIRE(restricted.size() <= k); // seed_hits are remembered, k returned
            if (f == 0) {
                CHECK(same_hits(linear, restricted)); // a full scan: the first k of the best 200 are the top k
                continue;
            }
            examined[i] += double(r.examined) / double(lib.views().size());
            for (const auto& h : restricted)
                recall[i] += std::any_of(linear.begin(), linear.end(), [&](const silo::lookup_hit& l) { return l.view == h.view; }) ? 1.0 / double(k) : 0.0;
        }
    }
    MESSAGE("seed_hits 50 -> 200: recall " << recall[0] / 39 << " -> " << recall[1] / 39 << ", examined " << examined[0] / 39 << " -> " << examined[1] / 39);
    CHECK(recall[1] >= recall[0]);
    CHECK(examined[1] > examined[0]);
}
