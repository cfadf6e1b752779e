// silo/track/tracker.hpp - the per-frame tracking path: observe, look up,
// build candidates, one Viterbi step (paper §2.2-2.3).
//
// What: `tracker<MaxCandidates>` owns no memory.  init() carves every buffer
//   it will ever use from one caller span (tracker_storage_bytes tells how
//   big), so push() - called once per frame - allocates nothing:
//     mask -> observe_silhouette (descriptor + chamfer grid)
//          -> lookup (k hits by rank sum): the whole library, or with
//             options.restricted near the last frame's hits (restricted_lookup.hpp)
//          -> candidates: every hit laid onto the observed box, plus its
//             kinetic jump (Fig. 4), each with zeta (Eq. 3, pixels)
//          -> Viterbi push with transition lambda * Delta(1) / gap (Eq. 2, 4).
//   A frame whose mask has no usable silhouette (empty, or shorter than
//   min_height_px) is pushed as skipped (§2.3) and interpolated afterwards.
//   The last `window` frames' candidates are kept in a ring, so decode()
//   (batch: window >= clip length) or commit() (online: window >= delay + 1)
//   can turn chosen candidate indices back into poses.
// Input -> output: masks, one per frame -> candidate indices per frame -> poses.
// Memory: tracker_storage_bytes(...) caller bytes; no allocation after init().
// Errors: tracker_status per call.
#pragma once

#include "silo/base/storage_carver.hpp"
#include "silo/base/insertion_sort.hpp"
#include "silo/body/body_dimensions.hpp"
#include "silo/library/lookup.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/library/restricted_lookup.hpp"
#include "silo/track/candidate_placement.hpp"
#include "silo/track/second_order_viterbi.hpp"
#include "silo/track/spline_smooth.hpp"
#include "silo/track/track_candidate.hpp"
#include "silo/track/viterbi.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <new>
#include <optional>
#include <span>

namespace silo {

struct tracker_options {
    lookup_options lookup{};    ///< k hits per frame (default 50)
    bool kinetic_jumps = true;  ///< add each hit's kinetic jump (doubles the candidates)
    float lambda = 1.0f;        ///< weight of Delta(1) against zeta (both pixels)
    bool second_order = false;  ///< chain with Delta(2) (pairs of candidates as states, §2.3 Eq. 5)
    float lambda2 = 1.0f;       ///< weight of Delta(2) when second_order
    int min_height_px = 12;     ///< a silhouette shorter than this is a failed segmentation: the frame is skipped
    restricted_lookup_options restricted{}; ///< search near the last frame's hits (pool A) with full scans (pool B) now and then
};

enum class tracker_status : std::uint8_t { ok = 0, skipped, storage_too_small, bad_library, bad_frame, capacity_exceeded };

constexpr const char* to_string(tracker_status s) noexcept {
    switch (s) {
    case tracker_status::ok: return "ok";
    case tracker_status::skipped: return "no usable silhouette: frame skipped";
    case tracker_status::storage_too_small: return "tracker storage too small";
    case tracker_status::bad_library: return "library has no views";
    case tracker_status::bad_frame: return "frame size differs from the size given to init";
    case tracker_status::capacity_exceeded: return "more frames than the tracker window holds";
    }
    return "unknown";
}

/// What one push() did.
struct tracker_frame_report {
    tracker_status status = tracker_status::ok;
    std::uint32_t hits = 0;       ///< library hits
    std::uint32_t candidates = 0; ///< candidates given to the chain
    float best_zeta = 0;          ///< smallest zeta among them (pixels)
    std::uint32_t examined = 0;   ///< library views scored by the lookup
    bool full_scan = false;       ///< the lookup scanned the whole library
    silhouette_frame frame{};     ///< observed bounding box (pixels)
};

template <std::size_t MaxCandidates = 128>
class tracker {
public:
    using chain = viterbi<MaxCandidates>;
    using frame_record = typename chain::frame_record;
    using chain2 = second_order_viterbi<MaxCandidates>;
    /// use_body()'s hits laid on by default: all of them (chain_frame says why).
    static constexpr std::size_t default_placed_hits = 0;

    /// Candidates a frame can have with options `o`: its hits, doubled by the kinetic jumps (at most
    /// MaxCandidates).  Every per-candidate buffer is sized by this, not by MaxCandidates.
    static constexpr std::size_t candidate_capacity(const tracker_options& o) noexcept {
        const std::size_t k = std::min(o.lookup.hits, o.kinetic_jumps ? MaxCandidates / 2 : MaxCandidates);
        return std::max<std::size_t>(1, std::min(MaxCandidates, o.kinetic_jumps ? 2 * k : k));
    }

    /// What storage_bytes() is made of (bytes; docs/embedded.md tabulates them).
    struct storage_breakdown {
        std::size_t observation = 0;  ///< the observed frame: descriptor, border and the 64 KB chamfer grid
        std::size_t scratch = 0;      ///< observe + lookup workspace (one region: they run one after the other)
        std::size_t hits = 0;         ///< the frame's lookup hits
        std::size_t candidates = 0;   ///< window x candidates (view + image mapping + zeta)
        std::size_t motion = 0;       ///< 3 frames x candidates of part motion states (Delta's inputs)
        std::size_t chain = 0;        ///< first-order back-pointers, window x MaxCandidates
        std::size_t chain2 = 0;       ///< second order: window x candidates^2 back-pointers + pair costs
        std::size_t restricted = 0;   ///< restricted lookup's seeds, marks and ranges
        std::size_t alignment = 0;
        constexpr std::size_t total() const noexcept {
            return observation + scratch + hits + candidates + motion + chain + chain2 + restricted + alignment;
        }
    };

    static constexpr storage_breakdown storage_parts(int w, int h, std::size_t views, std::size_t window,
                                                     const tracker_options& o = {}) noexcept {
        const std::size_t k = std::min(o.lookup.hits, MaxCandidates);
        const std::size_t n = candidate_capacity(o);
        storage_breakdown b;
        b.observation = sizeof(observed_silhouette);
        b.scratch = std::max(observe_workspace_bytes(w, h), lookup_workspace_bytes(views, o.lookup));
        b.hits = k * sizeof(lookup_hit);
        b.candidates = window * n * sizeof(track_candidate);
        b.motion = 3 * n * sizeof(part_motion_state);
        b.chain = window * sizeof(frame_record);
        b.chain2 = o.second_order ? chain2::storage_bytes(window, n) : 0;
        b.restricted = restricted_lookup_storage_bytes(views, k, o.restricted.enabled ? pose_neighbours_capacity : 0, o.restricted);
        b.alignment = 64 * 11;
        return b;
    }

    /// Bytes init() needs for w x h frames, a library of `views` views and a window of `window` frames
    /// (with o.restricted: for a neighbour table of up to pose_neighbours_capacity slots).
    static constexpr std::size_t storage_bytes(int w, int h, std::size_t views, std::size_t window,
                                               const tracker_options& o = {}) noexcept {
        return storage_parts(w, h, views, window, o).total();
    }

    /// Set up.  @param[in] window  frames of candidates kept (batch: the clip length; online: delay + 1)
    tracker_status init(const pose_library_view& lib, const body_dimensions& dims, int width, int height,
                        std::size_t window, std::span<std::byte> storage, const tracker_options& o = {}) noexcept {
        if (lib.empty() || lib.views().empty()) return tracker_status::bad_library;
        if (width <= 0 || height <= 0 || window == 0) return tracker_status::bad_frame;
        if (storage.size() < storage_bytes(width, height, lib.views().size(), window, o)) return tracker_status::storage_too_small;
        lib_ = lib;
        dims_ = dims;
        opt_ = o;
        weights_ = standard_motion_weights(dims.stature);
        own_body_ = false;
        width_ = width;
        height_ = height;
        window_ = window;
        k_ = std::min(o.lookup.hits, o.kinetic_jumps ? MaxCandidates / 2 : MaxCandidates);
        ncap_ = candidate_capacity(o);
        storage_carver carve(storage);
        auto take = [&](std::size_t bytes) { return carve.take(bytes); };
        // Observing and looking up run one after the other, and neither keeps anything in its
        // workspace for the other (observe_silhouette writes the observation to obs_): one region.
        const std::size_t scratch = std::max(observe_workspace_bytes(width, height), lookup_workspace_bytes(lib.views().size(), o.lookup));
        std::byte* const scratch_at = take(scratch);
        observe_ws_ = {scratch_at, scratch};
        lookup_ws_ = {scratch_at, scratch};
        obs_ = new (take(sizeof(observed_silhouette))) observed_silhouette{};
        hits_ = {reinterpret_cast<lookup_hit*>(take(k_ * sizeof(lookup_hit))), k_};
        auto* recs = reinterpret_cast<frame_record*>(take(window * sizeof(frame_record)));
        for (std::size_t i = 0; i < window; ++i) new (recs + i) frame_record{};
        cands_ = reinterpret_cast<track_candidate*>(take(window * ncap_ * sizeof(track_candidate)));
        for (auto& st : states_) st = reinterpret_cast<part_motion_state*>(take(ncap_ * sizeof(part_motion_state)));
        chain2_.reset();
        if (o.second_order) {
            const std::size_t bytes2 = chain2::storage_bytes(window, ncap_);
            std::byte* const at2 = take(bytes2);
            if (carve.overflowed()) return tracker_status::storage_too_small;
            chain2_.emplace(std::span<std::byte>(at2, bytes2), window, ncap_);
        }
        if (carve.overflowed()) return tracker_status::storage_too_small;
        const std::size_t search_bytes = restricted_lookup_storage_bytes(lib.views().size(), k_, lib.neighbours().max_neighbours(), o.restricted);
        std::byte* const search_at = take(search_bytes);
        if (carve.overflowed() || !search_.init(lib, k_, {search_at, search_bytes}, o.restricted)) return tracker_status::storage_too_small;
        chain_ = chain(std::span<frame_record>(recs, window));
        frames_ = 0;
        cur_ = 0;
        return tracker_status::ok;
    }

    /// Track one frame (nonzero = foreground).  Allocation-free.
    tracker_frame_report push(mask_view mask) noexcept {
        tracker_frame_report r;
        if (mask.width != width_ || mask.height != height_) {
            r.status = tracker_status::bad_frame;
            return r;
        }
        if (frames_ - chain_.committed_frames() + 1 > window_) {
            r.status = tracker_status::capacity_exceeded;
            return r;
        }
        const describe_status ds = observe_silhouette(mask, observe_ws_, *obs_);
        if (ds != describe_status::ok || obs_->frame.height < opt_.min_height_px) return chain_frame(ds, *obs_, {}, r);
        lookup_options lo = lookup_options_used();
        restricted_lookup_report rr;
        const std::size_t nh = search_.search(*obs_, lookup_ws_, hits_, lo, &rr);
        r.examined = rr.examined;
        r.full_scan = rr.full_scan;
        return chain_frame(ds, *obs_, hits_.first(nh), r);
    }

    /// The lookup push() runs (k hits; with kinetic jumps at most MaxCandidates / 2).
    lookup_options lookup_options_used() const noexcept {
        lookup_options lo = opt_.lookup;
        lo.hits = k_;
        lo.min_hits = std::min(lo.min_hits, k_);
        return lo;
    }

    /// Batch with the lookups done elsewhere (other threads: observe_silhouette + lookup_scan with
    /// lookup_options_used() per frame, which do not depend on each other without options.restricted):
    /// chain one frame from its observation and hits, as push() would.  Allocation-free.
    /// @param[in] ds  what observe_silhouette returned for the frame (not ok: the frame is skipped)
    tracker_frame_report push_looked_up(describe_status ds, const observed_silhouette& obs, std::span<const lookup_hit> hits,
                                        std::uint32_t examined) noexcept {
        tracker_frame_report r;
        if (frames_ - chain_.committed_frames() + 1 > window_) {
            r.status = tracker_status::capacity_exceeded;
            return r;
        }
        r.examined = examined;
        r.full_scan = examined >= lib_.views().size();
        return chain_frame(ds, obs, hits.first(std::min(hits.size(), k_)), r);
    }

private:
    tracker_frame_report chain_frame(describe_status ds, const observed_silhouette& obs, std::span<const lookup_hit> hits,
                                     tracker_frame_report& r) noexcept {
        r.frame = obs.frame;
        track_candidate* c = cands_ + (frames_ % window_) * ncap_;
        if (ds != describe_status::ok || obs.frame.height < opt_.min_height_px) {
            search_.lose_track();
            chain_.push_skip();
            if (chain2_) chain2_->push_skip();
            ++frames_;
            r.status = tracker_status::skipped;
            return r;
        }
        std::size_t nh = hits.size();
        std::size_t n = 0;
        float unary[MaxCandidates];
        part_motion_state* st = states_[cur_ % 3];
        float best = 1e30f;
        // Each hit placed and scored: by the library view's box and border, or by the body's own
        // silhouette (use_body); then, with a body, only the best body_hits of them go on.
        track_candidate base[MaxCandidates];
        nh = std::min(nh, MaxCandidates);
        // With a body and placed_hits > 0, only the best placed_hits of the hits by the library view's
        // own zeta are laid on (in the lookup's order): the placement is the second pass's largest
        // cost.  Not the default: 30 of 50 lowered the error on the nine shared foreign clips (6.07 ->
        // 5.77 px) but raised it on the generator's dance (16.7 -> 17.3 px, worst body 19.4 -> 24.0)
        // and lowered CASIA-B's fitted IoU (BENCHMARKS.md, issue 18's speed): mixed, so all are placed.
        std::uint16_t order[MaxCandidates];
        for (std::size_t i = 0; i < nh; ++i) order[i] = static_cast<std::uint16_t>(i);
        if (own_body_ && placed_hits_ > 0 && nh > placed_hits_) {
            float lz[MaxCandidates];
            for (std::size_t i = 0; i < nh; ++i) lz[i] = silhouette_mismatch_px(obs, lib_.views()[hits[i].view], hits[i].chamfer);
            insertion_sort(order, nh, [&](std::uint16_t a, std::uint16_t b) { return lz[a] < lz[b] || (lz[a] == lz[b] && a < b); });
            nh = placed_hits_;
            insertion_sort(order, nh, [](std::uint16_t a, std::uint16_t b) { return a < b; });
        }
        for (std::size_t i = 0; i < nh; ++i) {
            const lookup_hit& hit = hits[order[i]];
            base[i] = place_view(lib_, hit.view, obs.frame);
            base[i].chamfer = hit.chamfer;
            if (own_body_) {
                pose_vector q = candidate_pose(lib_, base[i]);
                base[i].zeta = place_by_silhouette(dims_, q, obs, width_, height_, shape_, placement_).zeta;
                base[i].tx = static_cast<float>(q[index(pose_parameter::image_tx)]);
                base[i].ty = static_cast<float>(q[index(pose_parameter::image_ty)]);
                base[i].scale = static_cast<float>(q[index(pose_parameter::image_scale)]);
            } else {
                base[i].zeta = silhouette_mismatch_px(obs, lib_.views()[hit.view], hit.chamfer);
            }
        }
        if (own_body_ && body_hits_ > 0 && nh > body_hits_) {
            std::partial_sort(base, base + body_hits_, base + nh,
                              [](const track_candidate& a, const track_candidate& b) { return a.zeta < b.zeta; });
            nh = body_hits_;
        }
        for (std::size_t i = 0; i < nh; ++i) {
            best = std::min(best, base[i].zeta);
            for (int j = 0; j < (opt_.kinetic_jumps ? 2 : 1) && n < ncap_; ++j) {
                track_candidate cj = base[i];
                cj.jump = static_cast<std::uint8_t>(j);
                c[n] = cj;
                compute_motion_state(dims_, candidate_pose(lib_, cj), st[n], weights_);
                unary[n] = cj.zeta;
                ++n;
            }
        }
        if (n == 0) {
            search_.lose_track();
            chain_.push_skip();
            if (chain2_) chain2_->push_skip();
            ++frames_;
            r.status = tracker_status::skipped;
            return r;
        }
        // States of the last two real frames (skipped frames do not advance the ring).
        const part_motion_state* prev = states_[(cur_ + 2) % 3];
        const part_motion_state* prev2 = states_[(cur_ + 1) % 3];
        const float lambda = opt_.lambda, lambda2 = opt_.lambda2;
        const motion_weights& w = weights_;
        auto d1 = [&](std::size_t i, std::size_t j, std::size_t gap) {
            return lambda * motion_difference(prev[i], st[j], w) / static_cast<float>(gap);
        };
        const std::span<const float> un(unary, n);
        if (chain2_) {
            chain2_->push(un, d1, [&](std::size_t hh, std::size_t i, std::size_t j) {
                return lambda2 * motion_acceleration(prev2[hh], prev[i], st[j]);
            });
            chain_.push_skip(); // keeps the first-order ring's frame count in step (unused in this mode)
        } else {
            chain_.push(un, d1);
        }
        cur_ = (cur_ + 1) % 3;
        ++frames_;
        r.hits = static_cast<std::uint32_t>(nh);
        r.candidates = static_cast<std::uint32_t>(n);
        r.best_zeta = best;
        return r;
    }

public:
    std::size_t frames() const noexcept { return frames_; }

    /// The best path over the frames not yet committed (batch: every frame; window >= frames()).
    /// @param[out] path  frames() - committed_frames() entries, viterbi_skipped for skipped frames.
    /// @return entries written
    std::size_t decode(std::span<std::int32_t> path) const noexcept {
        if (chain2_) return chain2_->decode(path);
        return chain_.decode(path);
    }
    /// Online (window >= delay + 1): fix the frames more than `delay` behind the newest
    /// (viterbi::commit, second_order_viterbi::commit), which never change afterwards.  Read their
    /// candidates before the next push(): the ring keeps only the last `window` frames.
    /// @param[out] fixed  the newly committed frames' states, oldest first.  @return how many
    std::size_t commit(std::size_t delay, std::span<std::int32_t> fixed) noexcept {
        const std::size_t n = chain_.commit(delay, fixed); // second order: keeps the unused ring in step
        return chain2_ ? chain2_->commit(delay, fixed) : n;
    }
    std::size_t committed_frames() const noexcept { return chain_.committed_frames(); }
    const chain& viterbi_chain() const noexcept { return chain_; }
    chain& viterbi_chain() noexcept { return chain_; }

    /// Candidate `state` of frame `f` (f within the last `window` frames).
    const track_candidate& candidate(std::size_t f, std::int32_t state) const noexcept {
        return cands_[(f % window_) * ncap_ + static_cast<std::size_t>(state)];
    }
    /// Its pose.
    pose_vector pose(std::size_t f, std::int32_t state) const noexcept { return candidate_pose(lib_, candidate(f, state)); }

    /// From now on, lay every candidate onto its observation with `body`'s own silhouette
    /// (candidate_placement.hpp: placement by silhouette distance, zeta of that body) instead of the
    /// library view's box and stored border, and measure motion on `body`.  WHY: the library is
    /// rendered with the standard figure; a performer calibrated to another body is judged by the
    /// silhouette that body makes.  Costs one outline and a few distance passes per hit (~15 us).
    /// @param[in] hits    keep only this many hits (the best by the body's zeta) for the chain; 0: all
    /// @param[in] placed  lay on only this many hits (the best by the library view's zeta, from the
    ///                    hits' chamfer sums); 0: all.  The default is the measured best (chain_frame).
    void use_body(const body_dimensions& body, body_shape shape = body_shape::normal, const placement_options& p = {},
                  std::size_t hits = 0, std::size_t placed = default_placed_hits) noexcept {
        dims_ = body;
        body_hits_ = hits;
        placed_hits_ = std::min(placed, MaxCandidates);
        shape_ = shape;
        placement_ = p;
        own_body_ = true;
        weights_ = standard_motion_weights(body.stature);
    }
    bool uses_body() const noexcept { return own_body_; }

    const pose_library_view& library() const noexcept { return lib_; }
    const body_dimensions& dimensions() const noexcept { return dims_; }
    const observed_silhouette& last_observation() const noexcept { return *obs_; }

private:
    pose_library_view lib_{};
    body_dimensions dims_{};
    bool own_body_ = false;
    body_shape shape_ = body_shape::normal;
    placement_options placement_{};
    std::size_t body_hits_ = 0, placed_hits_ = 0;
    tracker_options opt_{};
    motion_weights weights_{};
    int width_ = 0, height_ = 0;
    std::size_t window_ = 0, k_ = 0, ncap_ = 1, frames_ = 0;
    std::span<std::byte> observe_ws_, lookup_ws_;
    observed_silhouette* obs_ = nullptr;
    std::span<lookup_hit> hits_;
    track_candidate* cands_ = nullptr;
    part_motion_state* states_[3] = {nullptr, nullptr, nullptr};
    std::optional<chain2> chain2_{}; ///< second order only (it lives in the caller's storage; this is its handle)
    restricted_lookup search_{};
    int cur_ = 0;
    chain chain_{std::span<frame_record>{}};
};

/// Fill skipped frames (path entry viterbi_skipped, pose rows untouched) by linear
/// interpolation between the nearest real frames (copies at the ends); the torso yaw is
/// interpolated the short way round.  @param[in,out] poses  n x 38, row-major
inline void fill_skipped_poses(std::span<const std::int32_t> path, std::span<double> poses) noexcept {
    const std::size_t n = path.size(), d = pose_parameter_count;
    std::size_t prev = n;
    for (std::size_t f = 0; f < n; ++f) {
        if (path[f] == viterbi_skipped) continue;
        const std::size_t from = prev == n ? 0 : prev + 1;
        for (std::size_t g = from; g < f; ++g)
            for (std::size_t j = 0; j < d; ++j) {
                if (prev == n) {
                    poses[g * d + j] = poses[f * d + j];
                    continue;
                }
                const double t = double(g - prev) / double(f - prev);
                double a = poses[prev * d + j], b = poses[f * d + j];
                if (j == std::size_t(index(pose_parameter::torso_yaw))) b = nearest_turn(b, a);
                poses[g * d + j] = a + t * (b - a);
            }
        prev = f;
    }
    if (prev == n) return;
    for (std::size_t g = prev + 1; g < n; ++g)
        for (std::size_t j = 0; j < d; ++j) poses[g * d + j] = poses[prev * d + j];
}

/// Smooth a decoded pose sequence (§2.4): yaw unwrapped, then overlapping quadratic splines over
/// every parameter, then yaw wrapped back.  @param[in,out] poses n x 38; coeffs: spline_coefficient_count(n, 38)
inline spline_status smooth_poses(std::span<double> poses, std::size_t n, std::span<double> coeffs, std::span<double> out,
                                  const spline_options& o = {}) noexcept {
    const std::size_t d = pose_parameter_count;
    const std::size_t yaw = std::size_t(index(pose_parameter::torso_yaw));
    unwrap_angles(poses, n, d, yaw);
    const spline_status s = smooth_spline(poses, n, d, coeffs, out, o);
    for (std::size_t f = 0; f < n; ++f) {
        poses[f * d + yaw] = wrap_angle(poses[f * d + yaw]);
        if (s == spline_status::ok) out[f * d + yaw] = wrap_angle(out[f * d + yaw]);
    }
    return s;
}

} // namespace silo
