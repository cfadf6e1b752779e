// Background models: the batch sampler and robust estimate, its ghost repair
// (a person standing still is not absorbed), and the online model.
#include <doctest/doctest.h>

#include "synthetic.hpp"

#include "silo/segment/background_model.hpp"
#include "silo/segment/foreground.hpp"
#include "silo/segment/online_background.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

using silo::test::rect;

namespace {
constexpr int W = 96, H = 72;

// The scripted clip: empty for `empty` frames, then a person walks in from the left edge, stands
// still at `spot` for `stand` frames, and walks out to the right.
struct standing_clip {
    int empty = 5, walk = 10, stand = 45;
    rect spot{40, 12, 55, 62};
    int frames() const { return empty + walk + stand + walk; }
    std::vector<rect> people(int i) const {
        if (i < empty) return {};
        i -= empty;
        const int span = spot.x1 - spot.x0;
        if (i < walk) {
            const int x0 = i * spot.x0 / walk - span / 2;
            return {rect{std::max(0, x0), spot.y0, std::max(0, x0 + span), spot.y1}};
        }
        i -= walk;
        if (i < stand) return {spot};
        i -= stand;
        const int x0 = spot.x0 + (i + 1) * (W - spot.x0) / walk;
        if (x0 >= W) return {};
        return {rect{x0, spot.y0, std::min(W - 1, x0 + span), spot.y1}};
    }
};

} // namespace

TEST_CASE("segment: batch sampler keeps an evenly spaced subset of any length") {
    const int w = 8, h = 4;
    std::vector<std::byte> mem(silo::batch_background::required_bytes(w, h, 8));
    silo::batch_background bb(mem, w, h, 8);
    REQUIRE(bb.valid());
    CHECK(bb.capacity() == 8);
    std::vector<silo::rgb8> f(static_cast<std::size_t>(w * h));
    for (int i = 0; i < 100; ++i) {
        for (auto& p : f) p = silo::rgb8{static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i)};
        REQUIRE(bb.add(silo::rgb_view(f.data(), w, h)) == silo::background_status::ok);
    }
    CHECK(bb.frames_seen() == 100);
    CHECK(bb.samples() >= 4);
    CHECK(bb.samples() <= 8);
    CHECK(bb.stride() == 16);
    for (int k = 0; k < bb.samples(); ++k) CHECK(bb.sample(k).at(3, 2).y == static_cast<std::uint8_t>(k * 16)); // grey: Y = value
    // Knowing the length up front: the stride is set at once and frames between samples can be skipped.
    std::vector<std::byte> mem4(silo::batch_background::required_bytes(w, h, 8));
    silo::batch_background known(mem4, w, h, 8);
    known.expect_frames(100);
    CHECK(known.stride() == 16);
    int decoded = 0;
    for (int i = 0; i < 100; ++i) {
        if (!known.wants_next()) {
            known.pass();
            continue;
        }
        for (auto& p : f) p = silo::rgb8{static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i)};
        known.add(silo::rgb_view(f.data(), w, h));
        ++decoded;
    }
    CHECK(decoded == 7);
    CHECK(known.samples() == bb.samples());
    for (int k = 0; k < known.samples(); ++k) CHECK(known.sample(k).at(0, 0).y == bb.sample(k).at(0, 0).y);
    // Frames of another size are refused.
    std::vector<silo::rgb8> g(static_cast<std::size_t>((w + 1) * h));
    CHECK(bb.add(silo::rgb_view(g.data(), w + 1, h)) == silo::background_status::size_mismatch);
    // Odd and out-of-range capacities are clamped.
    std::vector<std::byte> mem2(silo::batch_background::required_bytes(w, h, 200));
    silo::batch_background big(mem2, w, h, 200);
    CHECK(big.capacity() == silo::batch_background::max_samples_limit);
    silo::batch_background none;
    std::vector<silo::background_pixel> model(static_cast<std::size_t>(w * h));
    CHECK(none.estimate(silo::mutable_background_view(model.data(), w, h)).status ==
          silo::background_status::workspace_too_small);
    std::vector<std::byte> mem3(silo::batch_background::required_bytes(w, h, 4));
    silo::batch_background empty(mem3, w, h, 4);
    CHECK(empty.estimate(silo::mutable_background_view(model.data(), w, h)).status == silo::background_status::no_samples);
}

TEST_CASE("segment: batch estimate is a robust mean and spread with outliers excluded") {
    const int w = 4, h = 2;
    std::vector<std::byte> mem(silo::batch_background::required_bytes(w, h, 20));
    silo::batch_background bb(mem, w, h, 20);
    std::vector<silo::rgb8> f(static_cast<std::size_t>(w * h));
    // Pixel 0: values 100 +- 6 (alternating 94/106) with 4 of 20 samples at 250 (someone walking by).
    for (int i = 0; i < 20; ++i) {
        const std::uint8_t v = i % 5 == 4 ? 250 : (i % 2 ? 106 : 94);
        for (auto& p : f) p = silo::rgb8{v, v, v};
        bb.add(silo::rgb_view(f.data(), w, h));
    }
    std::vector<silo::background_pixel> model(static_cast<std::size_t>(w * h));
    silo::batch_background_options o;
    o.ghost_passes = 0;
    REQUIRE(bb.estimate(silo::mutable_background_view(model.data(), w, h), o).status == silo::background_status::ok);
    CHECK(model[0].mean[0] == doctest::Approx(100.0).epsilon(0.01));
    CHECK(1.0f / model[0].inv_spread[0] == doctest::Approx(6.0 * std::sqrt(16.0 / 15.0)).epsilon(0.02));
    // Chroma of grey is 128 with no spread: the floor holds.
    CHECK(model[0].mean[1] == doctest::Approx(128.0));
    CHECK(1.0f / model[0].inv_spread[1] == doctest::Approx(o.floor.chroma));
}

TEST_CASE("segment: a person standing still for most of a clip is not absorbed (batch)") {
    silo::test::synthetic_scene scene(W, H, 11);
    const standing_clip clip;
    std::vector<std::vector<silo::rgb8>> frames;
    for (int i = 0; i < clip.frames(); ++i) frames.push_back(scene.frame(clip.people(i)));
    std::vector<std::byte> mem(silo::batch_background::required_bytes(W, H, 64));
    silo::batch_background bb(mem, W, H, 64);
    for (const auto& f : frames) bb.add(scene.view(f));
    REQUIRE(bb.samples() >= 32); // 70 frames through 64 slots: every second frame
    const int standing_frame = clip.empty + clip.walk + clip.stand / 2;

    // The plain per-pixel estimate over time absorbs the person (present in 2/3 of the frames) ...
    silo::test::segmenter plain(W, H);
    silo::batch_background_options o;
    o.ghost_passes = 0;
    bb.estimate(plain.model_view(), o);
    plain.run(scene.view(frames[static_cast<std::size_t>(standing_frame)]));
    CHECK(silo::test::score(plain.mask, W, H, {clip.spot}).recall < 0.1);

    // ... the ghost repair gives the person back.
    silo::test::segmenter fixed(W, H);
    const silo::batch_estimate_result est = bb.estimate(fixed.model_view());
    REQUIRE(est.status == silo::background_status::ok);
    CHECK(est.ghosts > 0);
    CHECK(est.repaired_pixels >= (clip.spot.x1 - clip.spot.x0 + 1) * (clip.spot.y1 - clip.spot.y0 + 1));
    for (const int i : {standing_frame, clip.empty + clip.walk, clip.empty + clip.walk + clip.stand - 1}) {
        const silo::foreground_result r = fixed.run(scene.view(frames[static_cast<std::size_t>(i)]));
        CHECK_FALSE(r.empty);
        const auto q = silo::test::score(fixed.mask, W, H, {clip.spot});
        CAPTURE(i);
        CHECK(q.recall > 0.98);
        CHECK(q.precision > 0.98);
    }
    // Empty frames stay empty, walking frames find the walker.
    CHECK(fixed.run(scene.view(frames[0])).empty);
    const int walking = clip.empty + clip.walk / 2;
    fixed.run(scene.view(frames[static_cast<std::size_t>(walking)]));
    CHECK(silo::test::score(fixed.mask, W, H, clip.people(walking)).recall > 0.95);
}

TEST_CASE("segment: a person standing still is not absorbed (online)") {
    silo::test::synthetic_scene scene(W, H, 12);
    standing_clip clip;
    clip.stand = 300; // far longer than the model's memory (1 / learning rate = 100 frames)
    silo::test::segmenter s(W, H);
    silo::online_background ob(s.model_view());
    std::vector<silo::ycc8> scratch(static_cast<std::size_t>(W * H));
    double last_recall = 0, last_precision = 0;
    for (int i = 0; i < clip.frames(); ++i) {
        const auto f = scene.frame(clip.people(i));
        if (i == 0) REQUIRE(ob.start(scene.view(f), silo::mutable_ycc_view(scratch.data(), W, H)) == silo::background_status::ok);
        const silo::foreground_result r = s.run(scene.view(f));
        REQUIRE(ob.update(s.ws) == silo::background_status::ok);
        if (i < clip.empty) CHECK(r.empty);
        if (i == clip.empty + clip.walk + clip.stand - 1) {
            const auto q = silo::test::score(s.mask, W, H, {clip.spot});
            last_recall = q.recall;
            last_precision = q.precision;
        }
    }
    CHECK(last_recall > 0.98);
    CHECK(last_precision > 0.98);
}

TEST_CASE("segment: the online model recovers when it starts with a person in view") {
    silo::test::synthetic_scene scene(W, H, 13);
    const rect spot{40, 12, 55, 62};
    silo::test::segmenter s(W, H);
    silo::online_background ob(s.model_view());
    std::vector<silo::ycc8> scratch(static_cast<std::size_t>(W * H));
    const auto first = scene.frame({spot});
    ob.start(scene.view(first), silo::mutable_ycc_view(scratch.data(), W, H));
    int ghosts = 0;
    silo::foreground_result r;
    for (int i = 0; i < 40; ++i) {
        const auto f = scene.frame({}); // the person has gone
        r = s.run(scene.view(f));
        ghosts += r.ghosts;
        ob.update(s.ws);
    }
    CHECK(ghosts > 0);   // the place they left was recognised as a ghost ...
    CHECK(r.empty);      // ... never reported as a silhouette,
    CHECK(r.ghosts == 0); // and learnt away.
    // A new visitor at that place is found against the recovered model.
    const auto f = scene.frame({spot});
    s.run(scene.view(f));
    CHECK(silo::test::score(s.mask, W, H, {spot}).recall > 0.98);
}

TEST_CASE("segment: online model absorbs a parked object only when asked to") {
    silo::test::synthetic_scene scene(W, H, 14);
    const rect parked{10, 40, 40, 60};
    for (const int absorb : {0, 30}) {
        silo::test::segmenter s(W, H);
        std::vector<std::uint16_t> counters(static_cast<std::size_t>(W * H));
        silo::online_background_options o;
        o.absorb_frames = absorb;
        silo::online_background ob(s.model_view(), o, counters);
        std::vector<silo::ycc8> scratch(static_cast<std::size_t>(W * H));
        const auto e = scene.frame({});
        ob.start(scene.view(e), silo::mutable_ycc_view(scratch.data(), W, H));
        silo::foreground_result r;
        for (int i = 0; i < 150; ++i) {
            const auto f = scene.frame(i < 5 ? std::vector<rect>{} : std::vector<rect>{parked});
            r = s.run(scene.view(f));
            ob.update(s.ws);
        }
        CAPTURE(absorb);
        if (absorb == 0)
            CHECK_FALSE(r.empty);
        else
            CHECK(r.empty);
    }
}
