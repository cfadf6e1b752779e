// silo/track/frame_tracker.hpp - the whole streaming tracker in one object, for
// an edge product: frames in, each pose out once it is final (paper §2.1-2.4).
//
// What: `frame_tracker<MaxCandidates>` composes the existing pieces, so changes
//   inside any of them flow through:
//     colour or grey frame -> online background model + foreground, graph cut,
//       largest component (segment_foreground, online_background)
//     -> mask -> silo::tracker<> (observe, lookup, candidates, chain step)
//     -> commit after `delay_frames` (tracker::commit: never changes afterwards)
//     -> the body pass (online_body_pass.hpp, on by default): the first
//        body.calibration_window committed frames held while the performer's body is
//        calibrated on them, then every committed pose fitted to its mask with it
//        and every later hit laid on with it (silo-track --online's pass)
//     -> skipped frames interpolated between real ones (fill_skipped_poses)
//     -> spline smoothing (smooth_poses) of the blocks around each frame, once
//        every frame they hold is committed: the batch's value for that frame.
//   next_pose() hands out the poses in frame order as they become final, with
//   the 20 points of interest in image pixels.  push_mask() skips the
//   segmentation (masks computed elsewhere, e.g. a const array on a
//   microcontroller, or silo-track's own background options).
// Labels: each committed pose's legs and arms are relabelled (limb_labels.hpp)
//   label_lag frames after its commit, then it enters the ring.
// Latency: a frame's pose is final delay_frames + label_lag later without smoothing, and
//   when its spline blocks are complete with it (2 x block - overlap - 1 more:
//   11-16 frames with the defaults).  finish() ends the stream: the rest come
//   from the blocks a batch run lays over the whole clip (the last aligned to
//   its end), so every pose is the batch's (yaw up to rounding: it is unwrapped
//   within the window).
// Memory: storage_bytes(...) caller bytes, carved by init(); nothing is
//   allocated after it (tests/track/no_allocation_test.cpp).  At 320 x 240 with
//   the default library: tracker_storage() (the tracker's part, docs/embedded.md)
//   plus 312 bytes a frame of the pose ring (121 frames by default, 171 with the body pass) and
//   29 KB of smoothing, plus the body pass's 9.2 MB (online_body_pass::storage_bytes), plus, when
//   it segments, about 135 bytes a pixel (model, graph cut, components, prior, person selector).
// Errors: frame_tracker_status from init(); per frame the tracker's report.
#pragma once

#include "silo/base/storage_carver.hpp"
#include "silo/base/image_view.hpp"
#include "silo/base/rgb8.hpp"
#include "silo/body/body_model.hpp"
#include "silo/segment/foreground.hpp"
#include "silo/segment/frame_segmenter.hpp"
#include "silo/segment/online_background.hpp"
#include "silo/segment/person_selection.hpp"
#include "silo/segment/silhouette_prior.hpp"
#include "silo/track/limb_labels.hpp"
#include "silo/track/online_body_pass.hpp"
#include "silo/track/spline_smooth.hpp"
#include "silo/track/tracker.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace silo {

/// The chain frame_tracker runs by default: silo-track --online's, second order over 30 hits,
/// lambda 0.5.  WHY (measured, docs/tracking-foreign.md and pipeline/src/clip_tracker.cpp): with
/// the body pass the first-order chain swaps legs on side walks, 30 hits were more accurate than
/// 50 on the foreign clips (and keep the second-order chain's pair states inside the 512 KB
/// tracker budget at 320 x 240), and lambda 0.5 beats 1 on the side walks.
constexpr tracker_options online_chain_options() noexcept {
    tracker_options t;
    t.second_order = true;
    t.lookup.hits = t.lookup.min_hits = 30;
    t.lambda = 0.5f;
    return t;
}

struct frame_tracker_options {
    tracker_options track = online_chain_options(); ///< lookup, chain, restricted search (tracker.hpp)
    std::size_t delay_frames = 13;    ///< commit delay (0.5 s at 25 frames/s)
    bool smooth = true;               ///< spline-smooth the committed poses (§2.4)
    spline_options spline{};          ///< block length and overlap
    std::size_t max_gap_frames = 64;  ///< longest run of frames without a silhouette that is interpolated (see ring_frames)
    bool segment = true;              ///< reserve the segmentation's storage (push_rgb / push_grey); false: push_mask only
    foreground_options foreground{};  ///< threshold, graph cut, keep (largest: the person selector's)
    online_background_options background{};
    silhouette_prior_options prior{}; ///< still pixels and the held silhouette (silhouette_prior.hpp)
    bool use_prior = true;            ///< pixels of someone standing still need less evidence next frame
    bool hold = true;                 ///< the model does not learn the last silhouette, grown by prior.radius
    bool relabel = true;              ///< one left and one right: each committed pose's legs and arms (limb_labels.hpp)
    limb_label_options labels{};
    std::size_t label_lag = 8;        ///< frames after its commit that a frame's labelling is decided (at most limb_labeller::max_lag)
    /// The body pass (online_body_pass.hpp): on by default; off (calibrate = fit_frames = false)
    /// where its few MB do not fit, e.g. a microcontroller.
    online_body_options body{};
};

enum class frame_tracker_status : std::uint8_t { ok = 0, storage_too_small, bad_options, tracker_failed };

constexpr const char* to_string(frame_tracker_status s) noexcept {
    switch (s) {
    case frame_tracker_status::ok: return "ok";
    case frame_tracker_status::storage_too_small: return "frame tracker storage too small";
    case frame_tracker_status::bad_options: return "bad frame tracker options";
    case frame_tracker_status::tracker_failed: return "the tracker could not start";
    }
    return "unknown";
}

/// One final pose.  Call next_pose() until it returns false after every push: frames not pulled
/// before ring_frames() more are committed are dropped.
struct committed_pose {
    std::size_t frame = 0;     ///< frame index since init()
    bool tracked = false;      ///< false: no usable silhouette; the pose is interpolated (or held)
    float zeta = 0;            ///< silhouette mismatch of the chosen candidate, pixels (0 when not tracked)
    pose_vector pose{};        ///< the 38 parameters, camera-relative (image_tx/ty/scale in pixels)
    std::array<std::array<float, 3>, point_count> points{}; ///< the 20 points: x right, y down, depth away (pixels)
};

template <std::size_t MaxCandidates = 128>
class frame_tracker {
public:
    using tracker_type = tracker<MaxCandidates>;
    static constexpr std::size_t d = pose_parameter_count;

    /// Frames of raw poses kept: the smoothing windows around the oldest frame not yet handed out
    /// (2 blocks + 2 steps) plus max_gap_frames.  A gap longer than that is handed out held (the
    /// last real pose, not smoothed) instead of interpolated: the only place the stream differs
    /// from a batch run beyond rounding.
    static constexpr std::size_t ring_frames(const frame_tracker_options& o) noexcept {
        const std::size_t bl = o.spline.block_length, step = bl > o.spline.overlap ? bl - o.spline.overlap : 1;
        // (with the body pass, the frames held while it calibrates as well)
        return 2 * bl + 2 * step + o.delay_frames + 2 + o.max_gap_frames + label_lag_frames(o) +
               (o.body.enabled() ? online_body_pass::window(o.body) : 0);
    }
    /// Frames a committed pose waits for its labels (0 without relabelling).
    static constexpr std::size_t label_lag_frames(const frame_tracker_options& o) noexcept {
        return o.relabel ? std::min(o.label_lag, limb_labeller::max_lag) : 0;
    }
    /// Frames of the widest smoothing window (3 blocks around a frame, or the clip's tail).
    static constexpr std::size_t smooth_frames(const frame_tracker_options& o) noexcept {
        const std::size_t bl = o.spline.block_length, step = bl > o.spline.overlap ? bl - o.spline.overlap : 1;
        return 3 * bl + step;
    }

    /// The segmentation's part of the options.
    static constexpr frame_segmenter_options segmenter_options(const frame_tracker_options& o) noexcept {
        frame_segmenter_options s;
        s.foreground = o.foreground;
        s.background = o.background;
        s.prior = o.prior;
        s.use_prior = o.use_prior;
        s.hold = o.hold;
        return s;
    }

    /// Bytes init() needs (the tracker's included).
    static constexpr std::size_t storage_bytes(int w, int h, std::size_t views, const frame_tracker_options& o = {}) noexcept {
        const std::size_t n = static_cast<std::size_t>(w > 0 ? w : 0) * static_cast<std::size_t>(h > 0 ? h : 0);
        const std::size_t r = ring_frames(o), m = smooth_frames(o);
        std::size_t b = 64 * 12 + tracker_type::storage_bytes(w, h, views, o.delay_frames + 1, o.track);
        b += (o.delay_frames + 1) * sizeof(std::int32_t);                       // commit buffer
        b += 64 + pending_capacity(o) * (d * sizeof(double) + sizeof(ring_entry)); // frames waiting for their labels
        b += r * (d * sizeof(double) + sizeof(ring_entry));                     // raw pose ring
        b += 2 * m * d * sizeof(double) + spline_coefficient_count(m, d, o.spline) * sizeof(double); // smoothing
        if (o.body.enabled()) b += 64 + online_body_pass::storage_bytes(w, h, o.body, o.delay_frames, label_lag_frames(o));
        if (o.segment) {
            b += 64 + frame_segmenter::required_bytes(w, h, segmenter_options(o)) + n * (sizeof(rgb8) + 1);
        } else {
            b += n; // the grey-to-mask buffer of push_grey is not needed either: masks only
        }
        return b;
    }

    /// Committed frames that wait for their labelling (limb_labels.hpp) before they enter the ring.
    static constexpr std::size_t pending_capacity(const frame_tracker_options& o) noexcept {
        return o.relabel ? label_lag_frames(o) + 2 : 1;
    }

    /// The tracker's part of storage_bytes (what silo-track reports as tracker_storage_bytes).
    static constexpr std::size_t tracker_storage(int w, int h, std::size_t views, const frame_tracker_options& o = {}) noexcept {
        return tracker_type::storage_bytes(w, h, views, o.delay_frames + 1, o.track);
    }

    frame_tracker() noexcept = default;
    frame_tracker(const frame_tracker&) = delete;
    frame_tracker& operator=(const frame_tracker&) = delete;

    frame_tracker_status init(const pose_library_view& lib, const body_dimensions& dims, int width, int height,
                              std::span<std::byte> storage, const frame_tracker_options& o = {}) noexcept {
        if (width <= 0 || height <= 0 || o.spline.block_length < 3 || o.spline.overlap >= o.spline.block_length)
            return frame_tracker_status::bad_options;
        if (storage.size() < storage_bytes(width, height, lib.views().size(), o)) return frame_tracker_status::storage_too_small;
        opt_ = o;
        dims_ = dims;
        w_ = width;
        h_ = height;
        const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
        storage_carver carve(storage);
        auto take = [&](std::size_t bytes) { return carve.take(bytes); };
        const std::size_t tb = tracker_storage(width, height, lib.views().size(), o);
        std::byte* const tat = take(tb);
        if (trk_.init(lib, dims, width, height, o.delay_frames + 1, {tat, tb}, o.track) != tracker_status::ok)
            return frame_tracker_status::tracker_failed;
        lib_ = &lib;
        start_dims_ = dims;
        tracker_storage_ = {tat, tb};
        fixed_ = {reinterpret_cast<std::int32_t*>(take((o.delay_frames + 1) * sizeof(std::int32_t))), o.delay_frames + 1};
        pending_n_ = pending_capacity(o);
        pending_pose_ = reinterpret_cast<double*>(take(pending_n_ * d * sizeof(double)));
        pending_ = reinterpret_cast<ring_entry*>(take(pending_n_ * sizeof(ring_entry)));
        pending_first_ = pending_count_ = 0;
        ring_n_ = ring_frames(o);
        ring_pose_ = reinterpret_cast<double*>(take(ring_n_ * d * sizeof(double)));
        ring_ = reinterpret_cast<ring_entry*>(take(ring_n_ * sizeof(ring_entry)));
        const std::size_t m = smooth_frames(o);
        local_ = {reinterpret_cast<double*>(take(m * d * sizeof(double))), m * d};
        local_out_ = {reinterpret_cast<double*>(take(m * d * sizeof(double))), m * d};
        const std::size_t nc = spline_coefficient_count(m, d, o.spline);
        coeffs_ = {reinterpret_cast<double*>(take(nc * sizeof(double))), nc};
        if (o.segment) {
            rgb_ = reinterpret_cast<rgb8*>(take(n * sizeof(rgb8)));
            mask_ = reinterpret_cast<std::uint8_t*>(take(n));
            // The segmentation steps silo-track's batch pipeline runs too (frame_segmenter.hpp).
            const frame_segmenter_options so = segmenter_options(o);
            const std::size_t sb = frame_segmenter::required_bytes(width, height, so);
            if (!segmenter_.reset({take(sb), sb}, width, height, so)) return frame_tracker_status::storage_too_small;
        } else {
            mask_ = reinterpret_cast<std::uint8_t*>(take(n));
        }
        body_on_ = o.body.enabled();
        if (body_on_) {
            const std::size_t bb = online_body_pass::storage_bytes(width, height, o.body, o.delay_frames, label_lag_frames(o));
            if (!pass_.reset({take(bb), bb}, width, height, o.body, o.delay_frames, label_lag_frames(o)))
                return frame_tracker_status::storage_too_small;
        }
        fitting_ = false;
        if (carve.overflowed()) return frame_tracker_status::storage_too_small;
        pushed_ = committed_ = emitted_ = 0;
        last_real_ = -1;
        finished_ = false;
        last_committed_first_ = last_committed_count_ = 0;
        labeller_.reset(o.labels, o.label_lag);
        exchanged_legs_ = exchanged_arms_ = 0;
        return frame_tracker_status::ok;
    }

    /// Start the background from a model estimated elsewhere (a plate, a batch estimate) instead
    /// of the first frame.  Before the first push_rgb/push_grey.
    void adopt_background(background_view model) noexcept {
        if (!opt_.segment || model.width != w_ || model.height != h_) return;
        const mutable_background_view m = segmenter_.model();
        for (int y = 0; y < h_; ++y)
            for (int x = 0; x < w_; ++x) m.at(x, y) = model.at(x, y);
        segmenter_.adopt();
    }

    /// A colour frame: segmented (online background, graph cut, largest component), then tracked.
    tracker_frame_report push_rgb(rgb_view frame, foreground_result* segmentation = nullptr) noexcept {
        tracker_frame_report r;
        if (!opt_.segment || frame.width != w_ || frame.height != h_) {
            r.status = tracker_status::bad_frame;
            return r;
        }
        // The prior of still pixels, the cut, the held silhouette kept out of the model, the person.
        const foreground_result fr = segmenter_.segment(frame, mutable_mask_view(mask_, w_, h_));
        if (segmentation) *segmentation = fr;
        if (!fr) {
            r.status = tracker_status::bad_frame;
            return r;
        }
        return push_mask(mask_view(mask_, w_, h_));
    }

    /// A grey frame (one byte a pixel): as push_rgb with R = G = B.
    tracker_frame_report push_grey(image_view<const std::uint8_t> frame, foreground_result* segmentation = nullptr) noexcept {
        if (!opt_.segment || frame.width != w_ || frame.height != h_) {
            tracker_frame_report r;
            r.status = tracker_status::bad_frame;
            return r;
        }
        for (int y = 0; y < h_; ++y) {
            const std::uint8_t* s = frame.row(y);
            rgb8* o = rgb_ + static_cast<std::size_t>(y) * static_cast<std::size_t>(w_);
            for (int x = 0; x < w_; ++x) o[x] = rgb8{s[x], s[x], s[x]};
        }
        return push_rgb(rgb_view(rgb_, w_, h_), segmentation);
    }

    /// A silhouette mask (nonzero = person), e.g. from elsewhere: tracked, committed after the delay.
    tracker_frame_report push_mask(mask_view mask) noexcept {
        last_committed_first_ = committed_;
        last_committed_count_ = 0;
        if (finished_) {
            tracker_frame_report r;
            r.status = tracker_status::capacity_exceeded;
            return r;
        }
        const tracker_frame_report r = trk_.push(mask);
        if (r.status != tracker_status::ok && r.status != tracker_status::skipped) return r;
        if (body_on_) pass_.push_mask(mask); // until its pose is committed and fitted
        ++pushed_;
        take_committed(trk_.commit(opt_.delay_frames, fixed_));
        // (on frames whose labels are decided: the label lag later than the chain's commit)
        if (body_on_ && !pass_.calibrated() && committed_ >= online_body_pass::window(opt_.body)) calibrate_body();
        return r;
    }

    /// End of the stream: the frames still inside the delay are decided (the chain's best path),
    /// and next_pose() hands out every remaining frame.
    void finish() noexcept {
        if (finished_) return;
        last_committed_first_ = committed_;
        last_committed_count_ = 0;
        if (body_on_ && !pass_.calibrated()) { // a stream shorter than the calibration window: on what it has
            while (pending_count_ > 0) release_pending();
            calibrate_body();
        }
        const std::size_t pending = trk_.frames() - trk_.committed_frames();
        if (pending && trk_.decode(fixed_) == pending) take_committed(pending);
        while (pending_count_ > 0) release_pending(); // the last labels, with the look-ahead that is left
        finished_ = true;
    }

    /// Decide the labels of the committed frames that wait for them now, with the look-ahead they
    /// have (a stream that ends before its body is calibrated calibrates on every committed frame).
    void release_labels() noexcept {
        last_committed_first_ = committed_;
        last_committed_count_ = 0;
        while (pending_count_ > 0) release_pending();
    }

    // --- the body pass online (docs/tracking-foreign.md): calibrate over the first seconds, then hold
    /// Called for every tracked frame as it is committed, before its pose enters the ring: e.g. lay
    /// the pose onto the frame's mask with the performer's body (silhouette_fit.hpp).  The hook may
    /// change the pose in place; it must not allocate if the caller's product must not.
    using pose_hook = void (*)(void* context, std::size_t frame, pose_vector& pose) noexcept;
    void set_pose_hook(pose_hook hook, void* context) noexcept {
        hook_ = hook;
        hook_context_ = context;
    }
    /// While held, next_pose() hands out nothing (the frames wait in the ring, ring_frames() of them).
    void hold(bool on) noexcept { held_ = on; }
    /// Run the body pass's fit and the hook again over the tracked committed frames from `from`
    /// still in the ring (e.g. those held while a body was being calibrated), and interpolate the
    /// skipped ones between them again.
    void refit(std::size_t from) noexcept {
        if (!hook_ && !fitting_) return;
        const std::size_t oldest = committed_ > ring_n_ ? committed_ - ring_n_ : 0;
        long prev = -1;
        for (std::size_t f = std::max({from, oldest, emitted_}); f < committed_; ++f) {
            if (ring_[slot(f)].state == viterbi_skipped) continue;
            double* q = &ring_pose_[slot(f) * d];
            pose_vector pv;
            for (std::size_t j = 0; j < d; ++j) pv[static_cast<int>(j)] = q[j];
            lay_on(f, pv);
            for (std::size_t j = 0; j < d; ++j) q[j] = pv[static_cast<int>(j)];
            if (prev >= 0) interpolate_gap(static_cast<std::size_t>(prev), f);
            prev = static_cast<long>(f);
        }
    }
    /// Lay the candidates of the frames pushed from now on with this body (tracker::use_body: the
    /// best `placed` hits by the library's zeta laid on, the best `hits` of those by the body's
    /// zeta chained), and give the 20 points on it.
    void use_body(const body_dimensions& body, std::size_t hits = 0,
                  std::size_t placed = tracker<MaxCandidates>::default_placed_hits) noexcept {
        dims_ = body;
        trk_.use_body(body, body_shape::normal, {}, hits, placed);
    }

    /// The next final pose, in frame order.  @return false when none is final yet (or all are out)
    bool next_pose(committed_pose& out) noexcept {
        if (held_ || (body_on_ && !pass_.calibrated()) || emitted_ >= committed_) return false;
        const std::size_t f = emitted_;
        // Frames below `oldest` may be gone from the ring by the time more are committed (the next
        // push commits one, finish() up to delay + 1): a window reaching below it cannot wait.
        // (finish() commits the delay's frames and releases the label lag's at once)
        const std::size_t reserve = finished_ ? 0 : opt_.delay_frames + 1 + label_lag_frames(opt_);
        const std::size_t oldest = committed_ + reserve > ring_n_ ? committed_ + reserve - ring_n_ : 0;
        bool forced = oldest > window_start(f); // the ring is about to drop frames this one's smoothing needs
        if (!opt_.smooth) {
            if (static_cast<long>(f) > last_real_ && !finished_ && !forced) return false;
            fill(out, f, &ring_pose_[slot(f) * d]);
            ++emitted_;
            return true;
        }
        const std::size_t bl = opt_.spline.block_length, step = bl - opt_.spline.overlap;
        std::size_t lo = 0, hi = 0;
        if (!finished_) {
            // The blocks containing f, and the block after the last of them, are regular blocks of
            // committed frames (start = b x step): smoothing just those gives the batch's value.
            const std::size_t b1 = f / step, b0 = f < bl ? 0 : (f - bl) / step + 1;
            lo = b0 * step;
            hi = b1 * step + bl;
            if (!forced && (committed_ < (b1 + 1) * step + bl || last_real_ < static_cast<long>(hi) - 1)) return false;
        } else {
            // The clip's length is known: the blocks holding f as smooth_poses lays them over the
            // whole clip (the last aligned to its end).  Smoothing just them gives f's batch value:
            // f lies outside the overlaps with the blocks beyond them, where their weights are 1.
            const std::size_t n = committed_;
            const std::size_t blocks = spline_block_count(n, opt_.spline), len = spline_block_size(n, opt_.spline);
            std::size_t b = 0;
            while (b + 1 < blocks && spline_block_start(b, n, opt_.spline) + len <= f) ++b;
            std::size_t b_last = b;
            while (b_last + 1 < blocks && spline_block_start(b_last + 1, n, opt_.spline) <= f) ++b_last;
            lo = spline_block_start(b, n, opt_.spline);
            hi = spline_block_start(b_last, n, opt_.spline) + len;
            forced = forced || lo < oldest || hi - lo > smooth_frames(opt_);
        }
        if (forced) { // a gap longer than the ring: hand the frame out as it is (held or interpolated, unsmoothed)
            fill(out, f, &ring_pose_[slot(f) * d]);
            ++emitted_;
            return true;
        }
        for (std::size_t g = lo; g < hi; ++g) std::memcpy(&local_[(g - lo) * d], &ring_pose_[slot(g) * d], d * sizeof(double));
        if (smooth_poses(local_.first((hi - lo) * d), hi - lo, coeffs_, local_out_.first((hi - lo) * d), opt_.spline) != spline_status::ok)
            return false;
        fill(out, f, &local_out_[(f - lo) * d]);
        ++emitted_;
        return true;
    }

    // --- what the frames committed by the last push_mask()/finish() were (read before the next push)
    std::size_t last_committed_first() const noexcept { return last_committed_first_; }
    std::size_t last_committed_count() const noexcept { return last_committed_count_; }
    /// Chain state of committed frame f (viterbi_skipped when it had no silhouette), its candidate's
    /// zeta and raw (unsmoothed) pose; valid while f is among the last ring_frames() committed.
    std::int32_t state(std::size_t f) const noexcept { return ring_[slot(f)].state; }
    float zeta(std::size_t f) const noexcept { return ring_[slot(f)].zeta; }
    std::span<const double> raw_pose(std::size_t f) const noexcept { return {&ring_pose_[slot(f) * d], d}; }

    std::size_t frames() const noexcept { return pushed_; }
    std::size_t committed_frames() const noexcept { return committed_; }
    /// Frames the chain has committed that wait for their labelling (label_lag of them at most).
    std::size_t labelling_frames() const noexcept { return pending_count_; }
    /// Frames whose legs (arms) the labelling exchanged so far.
    std::size_t exchanged_legs() const noexcept { return exchanged_legs_; }
    std::size_t exchanged_arms() const noexcept { return exchanged_arms_; }
    std::size_t emitted_frames() const noexcept { return emitted_; }
    const tracker_type& tracker_core() const noexcept { return trk_; }
    mask_view last_mask() const noexcept { return {mask_, w_, h_}; }
    const frame_tracker_options& options() const noexcept { return opt_; }
    /// The body pass (its body, calibration report, timings); meaningful when options().body.enabled().
    const online_body_pass& body_pass() const noexcept { return pass_; }

private:
    struct ring_entry {
        std::int32_t state = viterbi_skipped;
        float zeta = 0;
    };

    std::size_t slot(std::size_t f) const noexcept { return f % ring_n_; }

    // First frame of the smoothing window of frame f (the ring must still hold it).
    std::size_t window_start(std::size_t f) const noexcept {
        if (!opt_.smooth) return f;
        const std::size_t bl = opt_.spline.block_length, step = bl - opt_.spline.overlap;
        return f < bl ? 0 : ((f - bl) / step + 1) * step;
    }

    // Newly committed frames: their poses into the ring (before the next push overwrites the
    // tracker's candidate ring); the skipped ones since the previous real frame are interpolated
    // when the next real one arrives, as the batch does (held until then).
    void take_committed(std::size_t count) noexcept {
        for (std::size_t i = 0; i < count; ++i) {
            // The chain's pose is read now (the tracker's candidate ring moves on); it waits with the
            // frames after it until its labelling is decided (label_lag frames), then enters the ring.
            const std::size_t g = committed_ + pending_count_;
            const std::size_t k = (pending_first_ + pending_count_) % pending_n_;
            ring_entry& e = pending_[k];
            e.state = fixed_[i];
            e.zeta = 0;
            double* q = &pending_pose_[k * d];
            ++pending_count_;
            if (fixed_[i] != viterbi_skipped) {
                const pose_vector pv = trk_.pose(g, fixed_[i]);
                for (std::size_t j = 0; j < d; ++j) q[j] = pv[static_cast<int>(j)];
                e.zeta = trk_.candidate(g, fixed_[i]).zeta;
                if (opt_.relabel) labeller_.push(dims_, pv, g);
            }
            const std::size_t lag = opt_.relabel ? labeller_.lag() : 0;
            while (pending_count_ > lag) release_pending();
        }
    }

    // The oldest waiting frame: its labelling decided, then into the ring.
    void release_pending() noexcept {
        const ring_entry pe = pending_[pending_first_];
        pose_vector pv;
        for (std::size_t j = 0; j < d; ++j) pv[static_cast<int>(j)] = pending_pose_[pending_first_ * d + j];
        pending_first_ = (pending_first_ + 1) % pending_n_;
        --pending_count_;
        const std::size_t g = committed_;
        if (g >= emitted_ + ring_n_) emitted_ = g - ring_n_ + 1; // not pulled in time: the oldest are dropped
        ring_entry& e = ring_[slot(g)];
        double* q = &ring_pose_[slot(g) * d];
        e.state = pe.state;
        e.zeta = 0;
        ++committed_;
        ++last_committed_count_;
        if (pe.state == viterbi_skipped) {
            if (last_real_ >= 0) std::memcpy(q, &ring_pose_[slot(static_cast<std::size_t>(last_real_)) * d], d * sizeof(double));
            else std::fill(q, q + d, 0.0);
            return;
        }
        if (opt_.relabel) {
            const std::uint8_t swapped = labeller_.decide();
            exchanged_legs_ += swapped & 1u;
            exchanged_arms_ += (swapped >> 1) & 1u;
            pv = exchange_limbs(pv, swapped);
        }
        lay_on(g, pv);
        for (std::size_t j = 0; j < d; ++j) q[j] = pv[static_cast<int>(j)];
        e.zeta = pe.zeta;
        // Interpolate the gap (the part still in the ring) between the previous real frame and g.
        const std::size_t oldest = committed_ > ring_n_ ? committed_ - ring_n_ : 0;
        if (last_real_ < 0) {
            for (std::size_t h = std::max(oldest, emitted_); h < g; ++h) std::memcpy(&ring_pose_[slot(h) * d], q, d * sizeof(double));
        } else {
            const std::size_t a = static_cast<std::size_t>(last_real_);
            const double* qa = &ring_pose_[slot(a) * d];
            for (std::size_t h = std::max({a + 1, oldest, emitted_}); h < g; ++h) {
                if (a < oldest) break; // the gap's start left the ring: keep holding
                const double t = double(h - a) / double(g - a);
                double* qh = &ring_pose_[slot(h) * d];
                for (std::size_t j = 0; j < d; ++j) {
                    const double va = qa[j];
                    double vb = q[j];
                    if (j == std::size_t(index(pose_parameter::torso_yaw))) vb = nearest_turn(vb, va);
                    qh[j] = va + t * (vb - va);
                }
            }
        }
        last_real_ = static_cast<long>(g);
    }

    // A committed, labelled pose before it enters the ring: the body pass's fit, then the caller's hook.
    void lay_on(std::size_t g, pose_vector& pv) noexcept {
        if (fitting_) pass_.fit(g, pv);
        if (hook_) hook_(hook_context_, g, pv);
    }

    // The body pass's calibration, on the frames committed so far (held meanwhile): the body, the
    // candidates of the frames pushed from now on laid on with it, the held poses fitted with it;
    // then calibrated again on those fitted poses and fitted again (options().body.calibrations).
    void calibrate_body() noexcept {
        const online_body_options& bo = opt_.body;
        const std::size_t m = committed_;
        auto pose_of = [&](std::size_t f) {
            pose_vector pv;
            for (std::size_t j = 0; j < d; ++j) pv[static_cast<int>(j)] = ring_pose_[slot(f) * d + j];
            return pv;
        };
        auto state_of = [&](std::size_t f) { return ring_[slot(f)].state; };
        auto zeta_of = [&](std::size_t f) { return ring_[slot(f)].zeta; };
        pass_.calibrate(m, pose_of, state_of, zeta_of);
        if (bo.rechain && bo.calibrate && m > 0 && bo.fit_frames) {
            rechain_held();
        } else {
            use_body(pass_.dimensions(), bo.calibrate ? bo.second_pass_hits : 0, bo.placed_hits);
            if (!bo.fit_frames) return;
            fitting_ = true;
            refit(0);
        }
        for (std::size_t pass = 1; pass < bo.calibrations && bo.calibrate && m > 0; ++pass) {
            pass_.calibrate(m, pose_of, state_of, zeta_of);
            use_body(pass_.dimensions(), bo.second_pass_hits, bo.placed_hits);
            refit(0);
        }
    }

    // The frames pushed so far chained again, from their held masks, with the body just calibrated
    // (as batch chains its second pass with the body), each committed pose fitted with it.  The
    // consumer sees nothing of the first chain: its frames were held.  The frames this push
    // committed are reported as before (last_committed_*); the earlier ones changed too.
    void rechain_held() noexcept {
        const std::size_t n = pushed_, first = last_committed_first_;
        if (trk_.init(*lib_, start_dims_, w_, h_, opt_.delay_frames + 1, tracker_storage_, opt_.track) != tracker_status::ok) return;
        pushed_ = committed_ = emitted_ = 0;
        last_real_ = -1;
        pending_first_ = pending_count_ = 0;
        labeller_.reset(opt_.labels, opt_.label_lag);
        exchanged_legs_ = exchanged_arms_ = 0;
        use_body(pass_.dimensions(), opt_.body.second_pass_hits, opt_.body.placed_hits);
        fitting_ = true;
        for (std::size_t f = 0; f < n; ++f) {
            const mask_view m = pass_.unpacked_mask(f);
            if (m.empty()) break; // (cannot happen: every frame pushed is held until its pose is final)
            const tracker_frame_report r = trk_.push(m);
            if (r.status != tracker_status::ok && r.status != tracker_status::skipped) break;
            ++pushed_;
            take_committed(trk_.commit(opt_.delay_frames, fixed_));
        }
        last_committed_first_ = first;
        last_committed_count_ = committed_ > first ? committed_ - first : 0;
    }

    // Skipped frames between real frames a < b (both in the ring) interpolated again.
    void interpolate_gap(std::size_t a, std::size_t b) noexcept {
        const double* qa = &ring_pose_[slot(a) * d];
        const double* qb = &ring_pose_[slot(b) * d];
        for (std::size_t h = a + 1; h < b; ++h) {
            const double t = double(h - a) / double(b - a);
            double* qh = &ring_pose_[slot(h) * d];
            for (std::size_t j = 0; j < d; ++j) {
                double vb = qb[j];
                if (j == std::size_t(index(pose_parameter::torso_yaw))) vb = nearest_turn(vb, qa[j]);
                qh[j] = qa[j] + t * (vb - qa[j]);
            }
        }
    }

    void fill(committed_pose& out, std::size_t f, const double* q) const noexcept {
        out.frame = f;
        out.tracked = ring_[slot(f)].state != viterbi_skipped;
        out.zeta = ring_[slot(f)].zeta;
        for (std::size_t j = 0; j < d; ++j) out.pose[static_cast<int>(j)] = q[j];
        body_pose_frames fk;
        forward_kinematics(dims_, out.pose, fk);
        const double s = out.pose[index(pose_parameter::image_scale)];
        const double tx = out.pose[index(pose_parameter::image_tx)], ty = out.pose[index(pose_parameter::image_ty)];
        for (std::size_t k = 0; k < point_count; ++k) {
            const Eigen::Vector3d& p = fk.points[k];
            out.points[k] = {static_cast<float>(tx + s * p.x()), static_cast<float>(ty - s * p.y()), static_cast<float>(-s * p.z())};
        }
    }

    frame_tracker_options opt_{};
    body_dimensions dims_{};
    int w_ = 0, h_ = 0;
    tracker_type trk_{};
    std::span<std::int32_t> fixed_{};
    std::size_t ring_n_ = 1;
    double* ring_pose_ = nullptr;
    ring_entry* ring_ = nullptr;
    std::span<double> local_{}, local_out_{}, coeffs_{};
    rgb8* rgb_ = nullptr;
    std::uint8_t* mask_ = nullptr;
    frame_segmenter segmenter_{};
    std::size_t pushed_ = 0, committed_ = 0, emitted_ = 0;
    long last_real_ = -1;
    bool finished_ = false;
    std::size_t last_committed_first_ = 0, last_committed_count_ = 0;
    pose_hook hook_ = nullptr;
    void* hook_context_ = nullptr;
    limb_labeller labeller_{};
    double* pending_pose_ = nullptr;
    ring_entry* pending_ = nullptr;
    std::size_t pending_n_ = 1, pending_first_ = 0, pending_count_ = 0;
    std::size_t exchanged_legs_ = 0, exchanged_arms_ = 0;
    bool held_ = false;
    bool body_on_ = false, fitting_ = false;
    const pose_library_view* lib_ = nullptr;
    body_dimensions start_dims_{};
    std::span<std::byte> tracker_storage_{};
    online_body_pass pass_{};
};

} // namespace silo
