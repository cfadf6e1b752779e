// The per-frame tracking path (observe, lookup, candidates, Viterbi step) and the smoothing of a
// decoded clip make no heap allocation once the tracker is set up; nor does the per-frame
// segmentation (foreground with prior, shadows and hole filling, the silhouette prior and hold, the
// online model, person selection) or the batch model's two-pass estimate.
//
// How: this file replaces the global operator new/delete with versions that count calls while
// `counting` is set (every other test is unaffected: counting is off), and turns on Eigen's
// runtime malloc check (EIGEN_RUNTIME_NO_MALLOC) around the same calls.  Caveat: Eigen's check
// lives in inline functions, so it applies where the linker keeps this file's copies; the tracker
// uses fixed-size Eigen types only, which never allocate, and the operator new count covers the
// standard library.
#define EIGEN_RUNTIME_NO_MALLOC
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 pairs the replaced operator new (malloc) with std::free at inlined call sites and warns
// falsely; the pairing is right by construction.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include "support.hpp"

#include "segment/synthetic.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/render_silhouette.hpp"
#include "silo/io/library_builder.hpp"
#include "silo/track/body_calibration.hpp"
#include "silo/track/foot_lock.hpp"
#include "silo/track/gait_summary.hpp"
#include "silo/track/frame_tracker.hpp"
#include "silo/segment/online_background.hpp"
#include "silo/segment/person_selection.hpp"
#include "silo/segment/silhouette_prior.hpp"
#include "silo/segment/two_pass_background.hpp"
#include "silo/track/refine.hpp"
#include "silo/track/silhouette_fit.hpp"
#include "silo/track/world_placement.hpp"
#include "silo/track/tracker.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

// Under AddressSanitizer the sanitizer owns operator new; replacing it there would test the
// replacement, not the tracker, so the sanitizer build skips this file's case (the gcc builds run it).
#if defined(__SANITIZE_ADDRESS__)
#define SILO_NO_ALLOC_TEST_SKIPPED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SILO_NO_ALLOC_TEST_SKIPPED 1
#endif
#endif
#ifndef SILO_NO_ALLOC_TEST_SKIPPED
#define SILO_NO_ALLOC_TEST_SKIPPED 0
#endif

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
} // namespace

#if !SILO_NO_ALLOC_TEST_SKIPPED
void* operator new(std::size_t n) {
    if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
    if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif

TEST_CASE("no allocation: 300 frames through the per-frame tracking path (linear and restricted lookup), then smoothing, allocate nothing") {
    if (SILO_NO_ALLOC_TEST_SKIPPED) {
        MESSAGE("skipped under AddressSanitizer (it owns operator new); the gcc builds run this case");
        return;
    }
    // A small real library (09_06) and masks rendered from it beforehand (rendering is test set-up).
    silo::io::library_build_options lo;
    lo.azimuth_count = 12;
    lo.render_height_px = 96;
    lo.threads = 2;
    silo::io::built_library built;
    std::string err;
    REQUIRE(silo::io::build_library({(silo::test::source_dir() / "data/mocap/asf-amc/09/09_06.amc").string()}, lo, built, err));
    const auto bytes = silo::io::serialize_library(built, lo);
    silo::silo_file_view file;
    silo::pose_library_view lib;
    REQUIRE_FALSE(silo::silo_file_view::open(bytes.data(), bytes.size(), file));
    REQUIRE_FALSE(silo::pose_library_view::open(file, lib));

    const int w = 320, h = 240;
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    std::vector<std::vector<std::uint8_t>> masks;
    for (std::size_t p = 0; p < lib.poses().size() && masks.size() < 60; ++p) {
        silo::track_candidate c;
        c.view = std::uint32_t(p * lib.views_per_pose() + 3);
        c.scale = 80.f;
        c.tx = 160.f;
        c.ty = 120.f;
        const silo::pose_vector q = silo::candidate_pose(lib, c);
        silo::body_pose_frames fk;
        silo::forward_kinematics(dims, q, fk);
        std::array<silo::part_shape, silo::body_part_count> shapes;
        silo::body_part_shapes(dims, fk, shapes);
        std::vector<std::uint8_t> m(std::size_t(w) * h, 0);
        silo::render_silhouette(shapes, silo::ortho_camera{0, 0, 80.0, 160, 120}, {m.data(), w, h});
        masks.push_back(std::move(m));
    }
    masks.push_back(std::vector<std::uint8_t>(std::size_t(w) * h, 0));   // nobody: a skipped frame
    masks.push_back(std::vector<std::uint8_t>(std::size_t(w) * h, 255)); // all foreground

    const std::size_t frames = 300;
    REQUIRE_FALSE(lib.neighbours().empty()); // the restricted run below uses the table
    for (const int mode : {0, 1, 2, 3}) {
        const bool second_order = mode == 1, restricted = mode >= 2;
        CAPTURE(second_order);
        CAPTURE(restricted);
        using tracker_t = silo::tracker<64>;
        silo::tracker_options o;
        o.lookup.hits = o.lookup.min_hits = 30;
        o.second_order = second_order;
        o.restricted.enabled = restricted;
        o.restricted.full_scan_every = mode == 3 ? 0 : 7; // mode 3: pool B only to start and recover
        std::vector<std::byte> storage(tracker_t::storage_bytes(w, h, lib.views().size(), frames, o));
        auto trk = std::make_unique<tracker_t>();
        REQUIRE(trk->init(lib, dims, w, h, frames, storage, o) == silo::tracker_status::ok);
        std::vector<std::int32_t> path(frames);
        std::vector<double> raw(frames * silo::pose_parameter_count), out(raw.size()),
            coeffs(silo::spline_coefficient_count(frames, silo::pose_parameter_count));

        allocations = 0;
        Eigen::internal::set_is_malloc_allowed(false);
        counting = true;
        std::size_t skipped = 0, pool_a = 0;
        for (std::size_t f = 0; f < frames; ++f) {
            const auto& m = masks[f % masks.size()];
            const auto rep = trk->push({m.data(), w, h});
            skipped += rep.status == silo::tracker_status::skipped;
            pool_a += rep.status == silo::tracker_status::ok && !rep.full_scan;
        }
        const std::size_t decoded = trk->decode(path);
        for (std::size_t f = 0; f < frames; ++f)
            if (path[f] != silo::viterbi_skipped) {
                const silo::pose_vector q = trk->pose(f, path[f]);
                for (std::size_t j = 0; j < silo::pose_parameter_count; ++j) raw[f * silo::pose_parameter_count + j] = q[int(j)];
            }
        silo::fill_skipped_poses(path, raw);
        const auto ss = silo::smooth_poses(raw, frames, coeffs, out);
        counting = false;
        Eigen::internal::set_is_malloc_allowed(true);

        CHECK(allocations.load() == 0);
        CHECK(decoded == frames);
        CHECK(ss == silo::spline_status::ok);
        CHECK(skipped >= frames / masks.size()); // the empty frames were skipped
        if (restricted) CHECK(pool_a > frames / 2); // most frames searched pool A only
        else CHECK(pool_a == 0);
        MESSAGE("tracker working memory, 320x240, window " << frames << " frames, " << lib.views().size()
                << " views, second order " << second_order << ": " << storage.size() << " bytes ("
                << tracker_t::storage_bytes(w, h, lib.views().size(), 16, o) << " for a 16-frame online window)");
    }

    // Online: a ring of delay + 1 frames; each push is followed by a commit and the committed
    // frames' poses are read, as silo-track --online does.
    for (const bool second_order : {false, true}) {
        CAPTURE(second_order);
        using tracker_t = silo::tracker<64>;
        silo::tracker_options o;
        o.lookup.hits = o.lookup.min_hits = 30;
        o.second_order = second_order;
        const std::size_t delay = 15;
        std::vector<std::byte> storage(tracker_t::storage_bytes(w, h, lib.views().size(), delay + 1, o));
        auto trk = std::make_unique<tracker_t>();
        REQUIRE(trk->init(lib, dims, w, h, delay + 1, storage, o) == silo::tracker_status::ok);
        std::vector<std::int32_t> fixed(delay + 1);
        std::size_t committed = 0, real = 0, failures = 0;
        double checksum = 0;
        allocations = 0;
        Eigen::internal::set_is_malloc_allowed(false);
        counting = true;
        for (std::size_t f = 0; f < frames; ++f) {
            const auto& m = masks[f % masks.size()];
            const auto st = trk->push({m.data(), w, h}).status;
            failures += st != silo::tracker_status::ok && st != silo::tracker_status::skipped;
            const std::size_t k = trk->commit(delay, fixed);
            for (std::size_t i = 0; i < k; ++i, ++committed)
                if (fixed[i] != silo::viterbi_skipped) {
                    checksum += trk->pose(committed, fixed[i])[0];
                    ++real;
                }
        }
        counting = false;
        Eigen::internal::set_is_malloc_allowed(true);
        CHECK(allocations.load() == 0);
        CHECK(failures == 0); // the ring never overflowed
        CHECK(committed == frames - delay);
        CHECK(real > 0);
        CHECK(std::isfinite(checksum));
    }

    // The whole streaming object: colour frames (the person in a flat colour over a textured
    // background, after 8 empty frames the background model starts from) through segmentation,
    // tracking, commits and smoothing, every final pose pulled after each push, then finish().
    {
        using ft_t = silo::frame_tracker<64>;
        silo::frame_tracker_options fo;
        fo.track.lookup.hits = fo.track.lookup.min_hits = 30;
        fo.track.second_order = true;
        fo.delay_frames = 13;
        std::vector<std::byte> storage(ft_t::storage_bytes(w, h, lib.views().size(), fo));
        auto ft = std::make_unique<ft_t>();
        REQUIRE(ft->init(lib, dims, w, h, storage, fo) == silo::frame_tracker_status::ok);
        std::vector<silo::rgb8> frame(std::size_t(w) * h);
        std::vector<std::uint8_t> grey(std::size_t(w) * h);
        auto paint = [&](const std::vector<std::uint8_t>* m) {
            for (std::size_t i = 0; i < frame.size(); ++i) {
                const std::uint8_t b = std::uint8_t(40 + (i * 7919u) % 23u);
                frame[i] = (m && (*m)[i]) ? silo::rgb8{200, 90, 60} : silo::rgb8{b, b, b};
                grey[i] = (m && (*m)[i]) ? 210 : b;
            }
        };
        std::size_t pulled = 0, tracked = 0, failures = 0;
        silo::committed_pose cp;
        double checksum = 0;
        allocations = 0;
        Eigen::internal::set_is_malloc_allowed(false);
        counting = true;
        for (std::size_t f = 0; f < 120; ++f) {
            paint(f < 8 ? nullptr : &masks[f % (masks.size() - 2)]);
            const auto st = (f % 2 ? ft->push_grey({grey.data(), w, h}) : ft->push_rgb({frame.data(), w, h})).status;
            failures += st != silo::tracker_status::ok && st != silo::tracker_status::skipped;
            while (ft->next_pose(cp)) {
                ++pulled;
                tracked += cp.tracked;
                checksum += cp.points[0][0];
            }
        }
        ft->finish();
        while (ft->next_pose(cp)) ++pulled;
        counting = false;
        Eigen::internal::set_is_malloc_allowed(true);
        CHECK(allocations.load() == 0);
        CHECK(failures == 0);
        CHECK(pulled == 120);
        CHECK(tracked > 60);
        CHECK(std::isfinite(checksum));
        // The body pass (on by default) calibrated while streaming and fitted the poses, all of it
        // inside the counted loop.
        CHECK(ft->body_pass().calibrated());
        CHECK(ft->body_pass().calibration_frames_used() > 0);
        MESSAGE("frame_tracker, 320x240, second order, 30 hits, delay 13, segmenting, body pass: " << storage.size() << " bytes ("
                << ft_t::tracker_storage(w, h, lib.views().size(), fo) << " of them the tracker's)");
    }
}

TEST_CASE("no allocation: the body pass - candidates laid on with a calibrated body, calibration and the per-frame fit - allocates nothing") {
    if (SILO_NO_ALLOC_TEST_SKIPPED) {
        MESSAGE("skipped under AddressSanitizer (it owns operator new); the gcc builds run this case");
        return;
    }
    silo::io::library_build_options lo;
    lo.azimuth_count = 12;
    lo.render_height_px = 96;
    lo.threads = 2;
    silo::io::built_library built;
    std::string err;
    REQUIRE(silo::io::build_library({(silo::test::source_dir() / "data/mocap/asf-amc/09/09_06.amc").string()}, lo, built, err));
    const auto bytes = silo::io::serialize_library(built, lo);
    silo::silo_file_view file;
    silo::pose_library_view lib;
    REQUIRE_FALSE(silo::silo_file_view::open(bytes.data(), bytes.size(), file));
    REQUIRE_FALSE(silo::pose_library_view::open(file, lib));
    const int w = 320, h = 240;
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    const silo::body_dimensions body = silo::make_body_dimensions(silo::mocap_convention_proportions());
    std::vector<std::vector<std::uint8_t>> masks;
    for (std::size_t p = 0; p < lib.poses().size() && masks.size() < 24; p += 3) {
        silo::track_candidate c;
        c.view = std::uint32_t(p * lib.views_per_pose() + 3);
        c.scale = 80.f;
        c.tx = 160.f;
        c.ty = 120.f;
        silo::body_pose_frames fk;
        silo::forward_kinematics(dims, silo::candidate_pose(lib, c), fk);
        std::array<silo::part_shape, silo::body_part_count> shapes;
        silo::body_part_shapes(dims, fk, shapes);
        std::vector<std::uint8_t> m(std::size_t(w) * h, 0);
        silo::render_silhouette(shapes, silo::ortho_camera{0, 0, 80.0, 160, 120}, {m.data(), w, h});
        masks.push_back(std::move(m));
    }
    const std::size_t frames = 40, max_roi = std::size_t(w) * h;
    for (const bool second_order : {false, true}) {
        CAPTURE(second_order);
        using tracker_t = silo::tracker<64>;
        silo::tracker_options o;
        o.lookup.hits = o.lookup.min_hits = 30;
        o.second_order = second_order;
        std::vector<std::byte> storage(tracker_t::storage_bytes(w, h, lib.views().size(), frames, o));
        auto trk = std::make_unique<tracker_t>();
        REQUIRE(trk->init(lib, dims, w, h, frames, storage, o) == silo::tracker_status::ok);
        trk->use_body(body, silo::body_shape::normal, {}, 12);
        std::vector<std::int32_t> path(frames);
        // The fit's buffers: one observation, its scratch and the fitter itself, made beforehand.
        std::vector<std::byte> obs_storage(silo::refinement_observation_bytes(max_roi)),
            obs_scratch(silo::refinement_observe_workspace_bytes(w, h));
        auto fitter = std::make_unique<silo::silhouette_fit<4>>();
        silo::silhouette_fit_options fo;
        fo.pose_parameters = silo::all_pose_parameters;
        fo.iterations = 2;
        silo::body_calibration_options co;
        co.iterations = 2;
        silo::body_proportions bp = silo::mocap_convention_proportions();
        std::array<silo::fit_frame, 2> cal{};
        std::array<std::vector<std::byte>, 2> cal_storage;
        for (auto& cs : cal_storage) cs.resize(silo::refinement_observation_bytes(max_roi));
        std::array<silo::refinement_observation, 2> cal_obs{};
        double zeta_sum = 0;
        std::size_t fitted = 0;

        allocations = 0;
        Eigen::internal::set_is_malloc_allowed(false);
        counting = true;
        for (std::size_t f = 0; f < frames; ++f) trk->push({masks[f % masks.size()].data(), w, h});
        const std::size_t decoded = trk->decode(path);
        // Calibration on two frames, then the per-frame fit of a few.
        for (std::size_t i = 0; i < cal.size(); ++i) {
            const std::size_t f = 3 + 7 * i;
            if (path[f] == silo::viterbi_skipped) continue;
            if (!silo::observe_for_refinement({masks[f % masks.size()].data(), w, h}, cal_storage[i], obs_scratch, max_roi, cal_obs[i])) continue;
            cal[i].obs = &cal_obs[i];
            cal[i].pose = cal[i].prior = trk->pose(f, path[f]);
        }
        const silo::fit_report cr = silo::calibrate_body(*fitter, bp, cal, co);
        for (std::size_t f = 0; f < frames; f += 5) {
            if (path[f] == silo::viterbi_skipped) continue;
            silo::refinement_observation ob;
            if (!silo::observe_for_refinement({masks[f % masks.size()].data(), w, h}, obs_storage, obs_scratch, max_roi, ob)) continue;
            silo::fit_frame fr;
            fr.obs = &ob;
            fr.pose = fr.prior = trk->pose(f, path[f]);
            const silo::fit_report r = fitter->fit(bp, std::span<silo::fit_frame>(&fr, 1), fo);
            zeta_sum += r.zeta_after;
            fitted += r.status == silo::fit_status::ok;
        }
        counting = false;
        Eigen::internal::set_is_malloc_allowed(true);
        CHECK(allocations.load() == 0);
        CHECK(decoded == frames);
        CHECK(cr.status == silo::fit_status::ok);
        CHECK(fitted >= frames / 5 - 1);
        CHECK(std::isfinite(zeta_sum));
    }
}

TEST_CASE("no allocation: observing frames for refinement and refining spline blocks allocate nothing") {
    if (SILO_NO_ALLOC_TEST_SKIPPED) {
        MESSAGE("skipped under AddressSanitizer (it owns operator new); the gcc builds run this case");
        return;
    }
    // 22 frames of a figure swinging its legs, rendered beforehand (set-up).
    constexpr int w = 200, h = 200;
    constexpr std::size_t n = 22, d = silo::pose_parameter_count;
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    std::vector<std::vector<std::uint8_t>> masks;
    std::vector<double> values(n * d, 0.0);
    for (std::size_t f = 0; f < n; ++f) {
        silo::pose_vector q = silo::pose_vector::Zero();
        q[silo::index(silo::pose_parameter::l_shoulder_elevation)] = -1.3;
        q[silo::index(silo::pose_parameter::r_shoulder_elevation)] = -1.3;
        q[silo::index(silo::pose_parameter::l_hip_flexion)] = 0.4 * std::sin(0.3 * double(f));
        q[silo::index(silo::pose_parameter::r_hip_flexion)] = -0.4 * std::sin(0.3 * double(f));
        q[silo::index(silo::pose_parameter::torso_yaw)] = 1.5;
        q[silo::index(silo::pose_parameter::image_tx)] = 100;
        q[silo::index(silo::pose_parameter::image_ty)] = 100;
        q[silo::index(silo::pose_parameter::image_scale)] = 80;
        silo::body_pose_frames fk;
        silo::forward_kinematics(dims, q, fk);
        std::array<silo::part_shape, silo::body_part_count> shapes;
        silo::body_part_shapes(dims, fk, shapes);
        std::vector<std::uint8_t> m(std::size_t(w) * h, 0);
        silo::render_silhouette(shapes, silo::ortho_camera{0, 0, 80.0, 100, 100}, {m.data(), w, h});
        masks.push_back(std::move(m));
        for (std::size_t j = 0; j < d; ++j) values[f * d + j] = q[int(j)] + (j == 29 ? 0.2 : 0.0); // knees off
    }
    const std::size_t max_roi = std::size_t(w) * h;
    std::vector<std::vector<std::byte>> storage(n, std::vector<std::byte>(silo::refinement_observation_bytes(max_roi)));
    std::vector<std::byte> scratch(std::max(silo::silhouette_energy_workspace_bytes(max_roi, w),
                                            silo::refinement_observe_workspace_bytes(w, h)));
    std::vector<silo::refinement_observation> obs(n);
    std::vector<const silo::refinement_observation*> ptr(n, nullptr);
    std::vector<double> coeffs(silo::spline_coefficient_count(n, d)), out(n * d);
    auto nm = std::make_unique<silo::nelder_mead<2 * silo::default_refined_parameters.size()>>();
    silo::refine_options ro;
    ro.search.max_evaluations = 120;

    allocations = 0;
    Eigen::internal::set_is_malloc_allowed(false);
    counting = true;
    bool observed = true;
    for (std::size_t f = 0; f < n; ++f) {
        observed = observed && silo::observe_for_refinement({masks[f].data(), w, h}, storage[f], scratch, max_roi, obs[f]);
        ptr[f] = &obs[f];
    }
    const auto fit = silo::fit_spline_blocks(values, n, d, coeffs);
    double before = 0, after = 0;
    for (std::size_t b = 0; b < silo::spline_block_count(n); ++b) {
        const silo::refine_block_report r = silo::refine_spline_block(dims, coeffs, n, b, ptr, scratch, *nm, ro);
        before += r.before;
        after += r.after;
    }
    const auto ev = silo::evaluate_spline_blocks(coeffs, n, d, out);
    counting = false;
    Eigen::internal::set_is_malloc_allowed(true);

    CHECK(allocations.load() == 0);
    CHECK(observed);
    CHECK(fit == silo::spline_status::ok);
    CHECK(ev == silo::spline_status::ok);
    CHECK(after < before);
}

TEST_CASE("no allocation: world placement, foot contacts, foot locking and the gait summary allocate nothing") {
    if (SILO_NO_ALLOC_TEST_SKIPPED) {
        MESSAGE("AddressSanitizer build: the allocation counter is the sanitizer's, case skipped");
        return;
    }
    // A clip of 120 frames: the legs swing, the figure moves across the image; some frames are cut.
    const silo::body_dimensions body = silo::standard_body_dimensions();
    const std::size_t n = 120;
    std::vector<silo::pose_vector> poses(n, silo::rest_pose());
    std::vector<std::uint8_t> tracked(n, 1), cut(n, 0);
    std::vector<Eigen::Vector2d> bottoms(n);
    for (std::size_t f = 0; f < n; ++f) {
        const double ph = 2 * 3.14159265 * double(f) / 30.0;
        poses[f][silo::index(silo::pose_parameter::torso_yaw)] = -1.5708;
        poses[f][silo::index(silo::pose_parameter::l_hip_flexion)] = 0.4 * std::sin(ph);
        poses[f][silo::index(silo::pose_parameter::r_hip_flexion)] = -0.4 * std::sin(ph);
        poses[f][silo::index(silo::pose_parameter::image_tx)] = 300 - 2.0 * double(f);
        poses[f][silo::index(silo::pose_parameter::image_ty)] = 120;
        poses[f][silo::index(silo::pose_parameter::image_scale)] = 80;
        bottoms[f] = {300 - 2.0 * double(f), 200};
        cut[f] = f < 5;
    }
    std::vector<double> scratch(silo::world_scratch_size(n));
    std::vector<Eigen::Vector3d> roots(n), delta(3 * n);
    std::vector<std::uint8_t> flags(n);
    std::vector<silo::contact_flags> contacts(n);
    std::vector<silo::frame_soles> soles(n);
    std::vector<silo::foot_contact> list(n);
    silo::world_clip clip;

    allocations = 0;
    Eigen::internal::set_is_malloc_allowed(false);
    counting = true;
    const auto st = silo::place_in_world(body, poses, tracked, cut, bottoms, 30, {}, scratch, roots, flags, contacts, soles, clip);
    const silo::body_dimensions world = silo::scaled_body(body, clip.metres_per_model);
    const silo::foot_lock_report lock = silo::lock_feet(world, poses, roots, flags, contacts, soles, delta);
    const std::size_t c = silo::list_foot_contacts(soles, contacts, list);
    const silo::gait_summary g = silo::summarise_gait(roots, flags, std::span<const silo::foot_contact>(list.data(), c), 30, scratch);
    counting = false;
    Eigen::internal::set_is_malloc_allowed(true);

    CHECK(allocations.load() == 0);
    CHECK(st == silo::world_status::ok);
    CHECK(c > 0);
    CHECK(lock.rms_point_shift >= 0);
    CHECK(g.speed > 0);
}

TEST_CASE("no allocation: segmentation per frame (prior, shadows, holes, hold, online model, person selection) and the two-pass batch estimate allocate nothing") {
    if (SILO_NO_ALLOC_TEST_SKIPPED) {
        MESSAGE("skipped under AddressSanitizer (it owns operator new); the gcc builds run this case");
        return;
    }
    // Set-up: 60 frames of a person who walks in and stops, a second who walks past; buffers.
    constexpr int w = 96, h = 72, n = 60;
    silo::test::synthetic_scene scene(w, h, 41);
    std::vector<std::vector<silo::rgb8>> frames;
    for (int i = 0; i < n; ++i) {
        std::vector<silo::test::rect> people;
        if (i >= 10) people.push_back({std::min(40, 4 * (i - 10)), 10, std::min(40, 4 * (i - 10)) + 14, 60});
        if (i >= 30 && i < 50) people.push_back({90 - 3 * (i - 30), 14, 90 - 3 * (i - 30) + 12, 62});
        frames.push_back(scene.frame(people));
    }
    std::vector<std::byte> bmem(silo::batch_background::required_bytes(w, h, 16));
    silo::batch_background bb(bmem, w, h, 16);
    bb.expect_frames(n);
    for (const auto& f : frames) {
        if (!bb.wants_next()) {
            bb.pass();
            continue;
        }
        REQUIRE(bb.add(silo::rgb_view(f.data(), w, h)) == silo::background_status::ok);
    }
    std::vector<silo::background_pixel> model(std::size_t(w) * h);
    std::vector<std::byte> fmem(silo::foreground_workspace::required_bytes(w, h));
    silo::foreground_workspace ws(fmem, w, h);
    std::vector<std::byte> pmem(silo::silhouette_prior::required_bytes(w, h));
    silo::silhouette_prior prior(pmem, w, h, {5, 4});
    std::vector<std::byte> smem(silo::person_selector::required_bytes(w, h));
    silo::person_selector selector(smem, w, h);
    std::vector<std::uint8_t> mask(std::size_t(w) * h), fitted(std::size_t(w) * h, 0), scratch(std::size_t(w) * h);
    for (int y = 12; y < 58; ++y)
        for (int x = 42; x < 52; ++x) fitted[std::size_t(y) * w + x] = 255;
    silo::foreground_options fo;
    fo.keep = silo::keep_mode::all;
    const silo::mutable_background_view mv(model.data(), w, h);
    silo::online_background online(mv);

    allocations = 0;
    counting = true;
    const silo::two_pass_result tp = silo::estimate_two_pass(bb, mv, {}, fo, {}, ws, silo::mutable_mask_view(scratch.data(), w, h));
    online.adopt();
    long area = 0, selected = 0;
    for (int i = 0; i < n; ++i) {
        const silo::foreground_result r = silo::segment_foreground(silo::rgb_view(frames[std::size_t(i)].data(), w, h), mv, ws,
                                                                   silo::mutable_mask_view(mask.data(), w, h), fo, prior.prior());
        area += r.area;
        prior.update(silo::mask_view(mask.data(), w, h));
        if (i % 10 == 9) prior.set_external(silo::mask_view(fitted.data(), w, h));
        online.update(ws, prior.hold());
        selected += selector.select(silo::mutable_mask_view(mask.data(), w, h), silo::keep_mode::largest, 20).selected;
    }
    counting = false;

    CHECK(allocations.load() == 0);
    CHECK(tp);
    CHECK(area > 0);
    CHECK(selected > 0);
}
