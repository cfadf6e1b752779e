// silo::frame_tracker against the pieces it composes: the poses it streams are the batch
// smoothing of its committed path, and with a delay longer than the clip that path is the batch
// tracker's own.
#include "support.hpp"
#include "library/test_library.hpp"
#include "retargeted_trial.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/render_silhouette.hpp"
#include "silo/io/library_builder.hpp"
#include "silo/track/frame_tracker.hpp"

#include <cmath>
#include <memory>
#include <vector>

namespace {

using small_library = silo::test::test_library;

const small_library& library_09_06() {
    static const auto s = silo::test::build_test_library({"09/09_06.amc"}, [](silo::io::library_build_options& o) {
        o.azimuth_count = 12; o.render_height_px = 96;
    });
    return *s;
}

// The held-out walk 16_15 seen from the side, 320 x 240, with frames 30-33 empty (a gap).
std::vector<std::vector<std::uint8_t>> walk_masks(int w, int h, std::size_t frames) {
    const auto poses = silo::test::retargeted_trial("data/eval/mocap/asf-amc/16/16_15.amc");
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    std::vector<std::vector<std::uint8_t>> out;
    for (std::size_t f = 0; f < frames && f < poses.size(); ++f) {
        std::vector<std::uint8_t> m(std::size_t(w) * h, 0);
        if (f < 30 || f > 33) {
            silo::pose_vector q = poses[f];
            q[silo::index(silo::pose_parameter::torso_yaw)] = 1.5707963;
            silo::body_pose_frames fk;
            silo::forward_kinematics(dims, q, fk);
            std::array<silo::part_shape, silo::body_part_count> shapes;
            silo::body_part_shapes(dims, fk, shapes);
            const double cx = 80.0 + 2.0 * double(f);
            silo::render_silhouette(shapes, silo::ortho_camera{0, 0, 85.0, cx, 125}, {m.data(), w, h});
        }
        out.push_back(std::move(m));
    }
    return out;
}

} // namespace

TEST_CASE("frame_tracker: streamed poses are the batch smoothing of its committed path; a long delay commits the batch path") {
    const small_library& lib = library_09_06();
    const int w = 320, h = 240;
    const auto masks = walk_masks(w, h, 90);
    REQUIRE(masks.size() == 90);
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    constexpr std::size_t d = silo::pose_parameter_count;
    using ft_t = silo::frame_tracker<64>;
    for (const bool second_order : {false, true})
        for (const bool smooth : {true, false})
            for (const std::size_t delay : {std::size_t(13), std::size_t(200)}) {
                CAPTURE(second_order);
                CAPTURE(smooth);
                CAPTURE(delay);
                silo::frame_tracker_options fo;
                fo.track.lookup.hits = fo.track.lookup.min_hits = 20;
                fo.track.second_order = second_order;
                fo.delay_frames = delay;
                fo.smooth = smooth;
                fo.segment = false;
                fo.body.calibrate = fo.body.fit_frames = false; // the chain's own poses, as the tracker's
                std::vector<std::byte> storage(ft_t::storage_bytes(w, h, lib.view.views().size(), fo));
                auto ft = std::make_unique<ft_t>();
                REQUIRE(ft->init(lib.view, dims, w, h, storage, fo) == silo::frame_tracker_status::ok);
                std::vector<std::int32_t> path;
                std::vector<double> raw;
                std::vector<silo::committed_pose> streamed;
                std::size_t while_streaming = 0;
                auto take = [&] {
                    for (std::size_t g = ft->last_committed_first(); g < ft->last_committed_first() + ft->last_committed_count(); ++g) {
                        REQUIRE(g == path.size());
                        path.push_back(ft->state(g));
                        raw.resize((g + 1) * d, 0.0);
                        if (path.back() == silo::viterbi_skipped) continue;
                        const auto q = ft->raw_pose(g);
                        std::copy(q.begin(), q.end(), raw.begin() + std::ptrdiff_t(g * d));
                    }
                };
                silo::committed_pose cp;
                for (const auto& m : masks) {
                    const auto st = ft->push_mask({m.data(), w, h}).status;
                    REQUIRE((st == silo::tracker_status::ok || st == silo::tracker_status::skipped));
                    take();
                    while (ft->next_pose(cp)) streamed.push_back(cp);
                }
                while_streaming = streamed.size();
                ft->finish();
                take();
                while (ft->next_pose(cp)) streamed.push_back(cp);
                REQUIRE(path.size() == masks.size());
                REQUIRE(streamed.size() == masks.size());
                if (delay < masks.size()) CHECK(while_streaming > masks.size() / 2);
                else CHECK(while_streaming == 0);
                for (std::size_t f = 30; f <= 33; ++f) CHECK(path[f] == silo::viterbi_skipped);

                // Reference: the committed path's poses, gaps interpolated, the whole clip smoothed.
                silo::fill_skipped_poses(path, raw);
                std::vector<double> ref = raw;
                if (smooth) {
                    std::vector<double> coeffs(silo::spline_coefficient_count(masks.size(), d));
                    REQUIRE(silo::smooth_poses(raw, masks.size(), coeffs, ref) == silo::spline_status::ok);
                }
                std::size_t differ = 0;
                for (std::size_t f = 0; f < masks.size(); ++f) {
                    CHECK(streamed[f].frame == f);
                    CHECK(streamed[f].tracked == (path[f] != silo::viterbi_skipped));
                    for (std::size_t j = 0; j < d; ++j) differ += std::fabs(streamed[f].pose[int(j)] - ref[f * d + j]) > 1e-9;
                }
                CHECK(differ == 0);

                // The batch tracker over the whole clip decodes the path a long delay commits.
                if (delay >= masks.size()) {
                    using tracker_t = silo::tracker<64>;
                    std::vector<std::byte> ts(tracker_t::storage_bytes(w, h, lib.view.views().size(), masks.size(), fo.track));
                    auto trk = std::make_unique<tracker_t>();
                    REQUIRE(trk->init(lib.view, dims, w, h, masks.size(), ts, fo.track) == silo::tracker_status::ok);
                    for (const auto& m : masks) trk->push({m.data(), w, h});
                    std::vector<std::int32_t> batch(masks.size());
                    REQUIRE(trk->decode(batch) == masks.size());
                    CHECK(batch == path);
                }
            }
}

TEST_CASE("frame_tracker: init refuses short storage and bad options, and a mask of the wrong size") {
    const small_library& lib = library_09_06();
    using ft_t = silo::frame_tracker<64>;
    silo::frame_tracker_options fo;
    fo.segment = false;
    fo.track.lookup.hits = fo.track.lookup.min_hits = 10;
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    std::vector<std::byte> storage(ft_t::storage_bytes(160, 120, lib.view.views().size(), fo));
    auto ft = std::make_unique<ft_t>();
    CHECK(ft->init(lib.view, dims, 160, 120, std::span<std::byte>(storage).first(storage.size() - 1), fo) ==
          silo::frame_tracker_status::storage_too_small);
    silo::frame_tracker_options bad = fo;
    bad.spline.overlap = bad.spline.block_length;
    CHECK(ft->init(lib.view, dims, 160, 120, storage, bad) == silo::frame_tracker_status::bad_options);
    REQUIRE(ft->init(lib.view, dims, 160, 120, storage, fo) == silo::frame_tracker_status::ok);
    std::vector<std::uint8_t> m(100 * 100, 0);
    CHECK(ft->push_mask({m.data(), 100, 100}).status == silo::tracker_status::bad_frame);
    std::vector<silo::rgb8> rgb(160 * 120);
    CHECK(ft->push_rgb({rgb.data(), 160, 120}).status == silo::tracker_status::bad_frame); // no segmentation storage
    // Segmenting needs far more: the model and the graph cut's workspace.
    silo::frame_tracker_options seg = fo;
    seg.segment = true;
    CHECK(ft_t::storage_bytes(160, 120, lib.view.views().size(), seg) > storage.size() + 160 * 120 * 50);
}
