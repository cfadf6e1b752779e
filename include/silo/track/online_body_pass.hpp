// silo/track/online_body_pass.hpp - the body pass of a stream: calibrate the performer's body on
// the first seconds, then lay every committed pose onto its mask with it (docs/tracking-foreign.md).
//
// What: the chain picks library poses placed on the standard figure.  Batch silo-track then
//   calibrates the performer's body on the frames matched best and fits every pose to its mask
//   (silo/pipeline/fit_track.hpp).  Online the same two steps run on what the stream has shown:
//     - calibrate(): over the first calibration_window committed frames (their poses held back
//       meanwhile), the best calibration_frames of them by the chain's zeta, evenly spread, whose
//       silhouette does not touch the image's edge (select_calibration_frames, calibrate_body);
//     - fit(): each committed pose, before it is final, fitted to its frame's mask with that body
//       (silhouette_fit, the pose's prior its chained value).
//   frame_tracker runs it (frame_tracker_options::body); this object holds the masks until their
//   poses are fitted and the fit's workspace.
// Memory: storage_bytes() caller bytes, carved by reset(); nothing allocated.  At 320 x 240 with
//   the defaults 9.2 MB: the calibration's observations (6 MB: each frame's region of
//   interest, packed into one arena of calibration_roi_share of a frame per frame), the fitter
//   (0.7 MB), the masks held (79 frames, 0.8 MB, a bit a pixel), one whole-frame observation and
//   its workspace (1.6 MB).  A frame whose region does not fit in what is left of the arena is
//   not used for calibrating (calibration_frames_used() tells).
// Errors: reset() false when the storage is too small; fit() leaves the pose as it was when the
//   mask is gone or the fit fails.
#pragma once

#include "silo/base/storage_carver.hpp"
#include "silo/base/image_view.hpp"
#include "silo/base/mask_ring.hpp"
#include "silo/body/body_proportions.hpp"
#include "silo/track/body_calibration.hpp"
#include "silo/track/silhouette_energy.hpp"
#include "silo/track/silhouette_fit.hpp"
#include "silo/track/viterbi.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <span>

namespace silo {

/// The body and the fits' settings (not literal types: kept apart so frame_tracker_options stays
/// usable in constant expressions, e.g. to size a firmware's static arena).
struct online_body_fit {
    body_proportions start = mocap_convention_proportions(); ///< the body calibration starts from
    body_calibration_options calibration{}; ///< its fit.body_prior: the anthropometric prior (capture convention)
    silhouette_fit_options frame_fit = frame_fit_options(); ///< pose_parameters empty: all of them
};

struct online_body_options {
    bool calibrate = true;               ///< estimate the performer's body on the first frames
    bool fit_frames = true;              ///< lay every committed pose onto its mask with the body
    std::size_t calibration_window = 50; ///< committed frames calibrated on (2 s at 25 frames/s; at least 12)
    std::size_t calibrations = 2;        ///< calibrations over them, each on the poses the last one fitted (1..4)
    std::size_t calibration_frames = 12; ///< of them, the best by zeta, evenly spread (at most 16)
    double calibration_roi_share = 0.5;  ///< calibration arena: this share of a frame's pixels per calibration frame
    std::size_t second_pass_hits = 20;   ///< hits chained once the body is known: the best by the body's zeta (0: all)
    std::size_t placed_hits = 0;         ///< of the library's hits, laid on with the body (0: all)
    /// Chain the held frames again with the calibrated body before fitting them (batch's second
    /// pass, on the window): the first calibration's frames were chained with the standard figure.
    bool rechain = true;
    const online_body_fit* fit = nullptr; ///< start body, prior, fit settings (nullptr: online_body_fit{}; copied by init)
    /// Seconds now (e.g. a steady clock), for the report's timings; nullptr: no timings.
    double (*clock)() noexcept = nullptr;

    constexpr bool enabled() const noexcept { return calibrate || fit_frames; }
};

class online_body_pass {
public:
    static constexpr std::size_t max_calibration_frames = 16;
    using fitter_type = silhouette_fit<max_calibration_frames>;

    /// Frames whose masks are held: the calibration window and the frames pushed since, until
    /// their poses are committed and labelled (delay + label lag), with a margin.
    static constexpr std::size_t held_frames(const online_body_options& o, std::size_t delay_frames, std::size_t label_lag) noexcept {
        return window(o) + delay_frames + label_lag + 8;
    }
    static constexpr std::size_t window(const online_body_options& o) noexcept { return std::max<std::size_t>(12, o.calibration_window); }
    static constexpr std::size_t calibration_arena_bytes(int w, int h, const online_body_options& o) noexcept {
        const std::size_t k = std::min(o.calibration_frames, max_calibration_frames);
        const double share = std::clamp(o.calibration_roi_share, 0.0, 1.0);
        const std::size_t px = static_cast<std::size_t>(w > 0 ? w : 0) * static_cast<std::size_t>(h > 0 ? h : 0);
        return k * refinement_observation_bytes(static_cast<std::size_t>(share * static_cast<double>(px)));
    }
    static constexpr std::size_t storage_bytes(int w, int h, const online_body_options& o, std::size_t delay_frames,
                                               std::size_t label_lag) noexcept {
        if (!o.enabled()) return 0;
        const std::size_t px = static_cast<std::size_t>(w > 0 ? w : 0) * static_cast<std::size_t>(h > 0 ? h : 0);
        const std::size_t held = held_frames(o, delay_frames, label_lag);
        std::size_t b = 64 * 10 + mask_ring::storage_bytes(w, h, held);
        b += px;                                                    // an unpacked mask
        b += refinement_observation_bytes(px);                      // the frame's observation
        b += refinement_observe_workspace_bytes(w, h);              // observing it
        b += sizeof(fitter_type);
        if (o.calibrate) {
            b += calibration_arena_bytes(w, h, o);
            b += held * (sizeof(float) + sizeof(bool) + sizeof(std::size_t)); // zeta, usable, selection scratch
        }
        return b;
    }

    // Not inlined: inlined into frame_tracker::init of a firmware whose arena has no room for the
    // pass (it is off there), GCC's -Warray-bounds sees the fitter built past the arena's end on a
    // path that the size check above it never takes.
    [[gnu::noinline]] bool reset(std::span<std::byte> storage, int w, int h, const online_body_options& o, std::size_t delay_frames,
                                 std::size_t label_lag) noexcept {
        if (!o.enabled() || storage.size() < storage_bytes(w, h, o, delay_frames, label_lag)) return false;
        opt_ = o;
        w_ = w;
        h_ = h;
        const std::size_t px = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
        storage_carver carve(storage);
        auto take = [&](std::size_t bytes) { return carve.take(bytes); };
        const std::size_t held = held_frames(o, delay_frames, label_lag), mb = mask_ring::storage_bytes(w, h, held);
        if (!masks_.reset({take(mb), mb}, w, h, held)) return false;
        unpacked_ = reinterpret_cast<std::uint8_t*>(take(px));
        obs_storage_ = {take(refinement_observation_bytes(px)), refinement_observation_bytes(px)};
        scratch_ = {take(refinement_observe_workspace_bytes(w, h)), refinement_observe_workspace_bytes(w, h)};
        fitter_ = ::new (static_cast<void*>(take(sizeof(fitter_type)))) fitter_type();
        if (o.calibrate) {
            const std::size_t ab = calibration_arena_bytes(w, h, o), n = held;
            arena_ = {take(ab), ab};
            zeta_ = {reinterpret_cast<float*>(take(n * sizeof(float))), n};
            usable_ = {reinterpret_cast<bool*>(take(n * sizeof(bool))), n};
            select_ = {reinterpret_cast<std::size_t*>(take(n * sizeof(std::size_t))), n};
        }
        if (carve.overflowed()) return false;
        fit_ = o.fit ? *o.fit : online_body_fit{};
        body_ = fit_.start;
        dims_ = make_body_dimensions(body_);
        calibrated_ = false;
        fit_seconds_ = calibration_seconds_ = 0;
        calibration_ = {};
        calibration_used_ = 0;
        return true;
    }

    /// Keep the next frame's mask (call for every frame pushed, in order).
    bool push_mask(mask_view m) noexcept { return masks_.push(m); }

    /// Calibrate the body on committed frames [0, m) (those whose masks are still held): pose_of(f), state_of(f)
    /// and zeta_of(f) read the chain's pose, state and zeta of frame f.  Starts from the body the
    /// last calibration left (online_body_fit::start the first time).
    template <class PoseOf, class StateOf, class ZetaOf>
    fit_report calibrate(std::size_t m, PoseOf&& pose_of, StateOf&& state_of, ZetaOf&& zeta_of) noexcept {
        const double t0 = now();
        calibrated_ = true;
        fit_report rep;
        calibration_used_ = 0;
        m = std::min(m, zeta_.size());
        if (!opt_.calibrate || m == 0) {
            calibration_seconds_ += now() - t0;
            return rep;
        }
        for (std::size_t f = 0; f < m; ++f) {
            zeta_[f] = zeta_of(f);
            usable_[f] = state_of(f) != viterbi_skipped && masks_.holds(f) && !masks_.touches_edge(f);
        }
        std::size_t chosen[max_calibration_frames];
        const std::size_t want = std::min(opt_.calibration_frames, max_calibration_frames);
        const std::size_t k = select_calibration_frames(zeta_.first(m), usable_.first(m), std::span<std::size_t>(chosen, want),
                                                        select_.first(m));
        refinement_observation obs[max_calibration_frames];
        fit_frame frames[max_calibration_frames];
        const std::size_t px = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
        std::size_t used = 0, arena_used = 0;
        for (std::size_t i = 0; i < k; ++i) {
            refinement_observation whole;
            if (!masks_.unpack(chosen[i], mutable_mask_view(unpacked_, w_, h_)) ||
                !observe_for_refinement(mask_view(unpacked_, w_, h_), obs_storage_, scratch_, px, whole))
                continue;
            // Its region alone into the arena: the same values, in the space the region needs.
            const std::size_t bytes = refinement_observation_bytes(static_cast<std::size_t>(whole.width) * static_cast<std::size_t>(whole.height));
            if (arena_used + bytes > arena_.size()) continue;
            obs[used] = copy_observation(whole, arena_.subspan(arena_used, bytes));
            arena_used += bytes;
            frames[used].obs = &obs[used];
            frames[used].pose = frames[used].prior = pose_of(chosen[i]);
            ++used;
        }
        calibration_used_ = used;
        if (used > 0) rep = calibrate_body(*fitter_, body_, std::span<fit_frame>(frames, used), fit_.calibration);
        dims_ = make_body_dimensions(body_);
        calibration_ = rep;
        calibration_seconds_ += now() - t0;
        return rep;
    }

    /// Lay `pose` (frame f's committed pose) onto f's mask with the body.  @return false when
    /// frame fitting is off, the mask is no longer held or the fit failed (the pose is unchanged)
    bool fit(std::size_t f, pose_vector& pose) noexcept {
        if (!opt_.fit_frames) return false;
        const double t0 = now();
        bool ok = false;
        const std::size_t px = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
        refinement_observation o;
        if (masks_.unpack(f, mutable_mask_view(unpacked_, w_, h_)) &&
            observe_for_refinement(mask_view(unpacked_, w_, h_), obs_storage_, scratch_, px, o)) {
            fit_frame fr;
            fr.obs = &o;
            fr.pose = fr.prior = pose;
            silhouette_fit_options fo = fit_.frame_fit;
            if (fo.pose_parameters.empty()) fo.pose_parameters = all_pose_parameters;
            fo.body_parameters = {};
            if (fitter_->fit(body_, std::span<fit_frame>(&fr, 1), fo).status == fit_status::ok) {
                pose = fr.pose;
                ok = true;
            }
        }
        fit_seconds_ += now() - t0;
        return ok;
    }

    /// Frame f's held mask, unpacked (valid until the next unpack or fit); empty when not held.
    mask_view unpacked_mask(std::size_t f) noexcept {
        if (!masks_.unpack(f, mutable_mask_view(unpacked_, w_, h_))) return {};
        return {unpacked_, w_, h_};
    }
    bool calibrated() const noexcept { return calibrated_; }
    const body_proportions& body() const noexcept { return body_; }
    const body_dimensions& dimensions() const noexcept { return dims_; }
    const online_body_options& options() const noexcept { return opt_; }
    /// The last calibration's report and the frames it used.
    const fit_report& calibration_report() const noexcept { return calibration_; }
    std::size_t calibration_frames_used() const noexcept { return calibration_used_; }
    /// Seconds spent calibrating and fitting frames (0 without options().clock).
    double calibration_seconds() const noexcept { return calibration_seconds_; }
    double fit_seconds() const noexcept { return fit_seconds_; }

private:
    double now() const noexcept { return opt_.clock ? opt_.clock() : 0.0; }

    // An observation's region copied into `to` (refinement_observation_bytes of its own pixels).
    static refinement_observation copy_observation(const refinement_observation& from, std::span<std::byte> to) noexcept {
        const std::size_t px = static_cast<std::size_t>(from.width) * static_cast<std::size_t>(from.height);
        auto* dist = reinterpret_cast<float*>(detail::align64(to.data()));
        auto* border = reinterpret_cast<point2i*>(detail::align64(reinterpret_cast<std::byte*>(dist + px)));
        auto* inside = reinterpret_cast<std::uint8_t*>(detail::align64(reinterpret_cast<std::byte*>(border + px)));
        std::memcpy(dist, from.distance, px * sizeof(float));
        std::memcpy(border, from.border, from.border_count * sizeof(point2i));
        std::memcpy(inside, from.inside, px);
        refinement_observation r = from;
        r.distance = dist;
        r.border = border;
        r.inside = inside;
        return r;
    }

    online_body_options opt_{};
    online_body_fit fit_{};
    int w_ = 0, h_ = 0;
    mask_ring masks_{};
    std::uint8_t* unpacked_ = nullptr;
    std::span<std::byte> obs_storage_{}, scratch_{}, arena_{};
    fitter_type* fitter_ = nullptr;
    std::span<float> zeta_{};
    std::span<bool> usable_{};
    std::span<std::size_t> select_{};
    body_proportions body_{};
    body_dimensions dims_{};
    bool calibrated_ = false;
    fit_report calibration_{};
    std::size_t calibration_used_ = 0;
    double calibration_seconds_ = 0, fit_seconds_ = 0;
};

} // namespace silo
