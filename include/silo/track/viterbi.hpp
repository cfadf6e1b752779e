// silo/track/viterbi.hpp - choose one candidate per frame minimising
//     E = sum_i zeta_i(c_i) + lambda * sum_i Delta(c_{i-1}, c_i)     (paper Eq. 2)
// by dynamic programming (forward pass, back-tracking).
//
// What: `viterbi<MaxCandidates>` keeps, per frame, the best cumulative cost
//   of every candidate and a back-pointer to its best predecessor.  The
//   back-pointer table lives in CALLER storage (a span of frame_capacity
//   frame records), used as a ring buffer, so:
//     * batch mode: capacity >= number of frames; decode() back-tracks the
//       whole clip at the end;
//     * incremental mode (§3.4): capacity >= delay + 1; commit(delay) fixes
//       the frame `delay` frames back on the current best path and prunes
//       every path that disagrees with it, so committed frames never change.
//   Frames whose segmentation failed are pushed with push_skip(): no
//   candidates; the next frame connects straight to the last real frame and
//   the transition callback is told the gap (the skipped poses are then
//   interpolated by the caller, §2.3).
// Input -> output: per frame, unary costs of n <= MaxCandidates candidates and
//   a callable transition(prev_index, index, gap) -> cost; out: candidate indices.
// Complexity: O(n_prev * n) transition calls per frame; decode O(frames).
// Memory: MaxCandidates floats inline + the caller's frame records;
//   nothing is allocated.  Errors: status codes, never exceptions.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace silo {

enum class viterbi_status : std::uint8_t {
    ok = 0,
    too_many_candidates, ///< n > MaxCandidates
    no_candidates,       ///< push() with n == 0 (use push_skip for a failed frame)
    capacity_exceeded,   ///< more frames in the window than the back-pointer storage holds
    empty,               ///< decode/commit before any real frame
};

/// Marker stored for skipped frames in decoded paths.
inline constexpr std::int32_t viterbi_skipped = -1;

template <std::size_t MaxCandidates>
class viterbi {
    static_assert(MaxCandidates > 0 && MaxCandidates < 65535, "back-pointers are 16-bit");

public:
    using backpointer = std::uint16_t;
    static constexpr backpointer no_predecessor = 0xFFFF;

    /// One frame of the back-pointer table (caller storage holds frame_capacity of these).
    struct frame_record {
        std::uint16_t count = 0; ///< candidates in this frame; 0 for a skipped frame
        backpointer from[MaxCandidates];
    };

    /// @param[in] storage  frame_capacity records, caller-owned: >= the clip length in batch
    ///                     mode, >= delay + 1 in incremental mode
    explicit viterbi(std::span<frame_record> storage) noexcept : storage_(storage) {}

    void reset() noexcept {
        frames_ = 0;
        n_prev_ = 0;
        gap_ = 0;
        committed_ = 0;
    }

    std::size_t frames() const noexcept { return frames_; }           ///< pushed so far, real and skipped
    std::size_t committed_frames() const noexcept { return committed_; } ///< fixed by commit()
    std::size_t capacity() const noexcept { return storage_.size(); }

    /// Add a frame.
    /// @param[in] unary  n <= MaxCandidates candidate costs (zeta, already weighted)
    /// @param transition callable (std::size_t prev, std::size_t cur, std::size_t gap) -> float: the
    ///        weighted motion cost between candidate `prev` of the previous REAL frame and
    ///        candidate `cur` of this one; gap is 1 for consecutive frames, 1 + skipped frames otherwise.
    template <class Transition>
    viterbi_status push(std::span<const float> unary, Transition&& transition) {
        const std::size_t n = unary.size();
        if (n > MaxCandidates) return viterbi_status::too_many_candidates;
        if (n == 0) return viterbi_status::no_candidates;
        if (frames_ - committed_ + 1 > storage_.size()) return viterbi_status::capacity_exceeded;
        frame_record& rec = record(frames_);
        float next[MaxCandidates];
        constexpr float inf = std::numeric_limits<float>::infinity();
        if (n_prev_ == 0) {
            for (std::size_t j = 0; j < n; ++j) {
                next[j] = unary[j];
                rec.from[j] = no_predecessor;
            }
        } else {
            const std::size_t gap = gap_ + 1;
            for (std::size_t j = 0; j < n; ++j) {
                float best = inf;
                std::size_t arg = 0;
                for (std::size_t i = 0; i < n_prev_; ++i) {
                    if (!(cost_[i] < inf)) continue; // pruned by commit()
                    const float c = cost_[i] + static_cast<float>(transition(i, j, gap));
                    if (c < best) {
                        best = c;
                        arg = i;
                    }
                }
                next[j] = best + unary[j];
                rec.from[j] = static_cast<backpointer>(arg);
            }
        }
        std::copy(next, next + n, cost_);
        rec.count = static_cast<std::uint16_t>(n);
        n_prev_ = n;
        gap_ = 0;
        ++frames_;
        return viterbi_status::ok;
    }

    /// A frame with no usable observation (its segmentation failed).
    viterbi_status push_skip() noexcept {
        if (frames_ - committed_ + 1 > storage_.size()) return viterbi_status::capacity_exceeded;
        record(frames_).count = 0;
        ++gap_;
        ++frames_;
        return viterbi_status::ok;
    }

    /// Best cumulative cost so far (infinity before the first real frame).
    float best_cost() const noexcept { return n_prev_ ? cost_[best_state()] : std::numeric_limits<float>::infinity(); }

    /// Cumulative cost of candidate i of the newest real frame.
    float cost(std::size_t i) const noexcept { return i < n_prev_ ? cost_[i] : std::numeric_limits<float>::infinity(); }

    /// Back-track the best path over the uncommitted frames [committed_frames(), frames()).
    /// @param[out] path  frames() - committed_frames() entries; viterbi_skipped for skipped frames
    /// @return entries written (0 if `path` is too short or nothing is pending)
    std::size_t decode(std::span<std::int32_t> path) const noexcept {
        const std::size_t count = frames_ - committed_;
        if (count == 0 || path.size() < count) return 0;
        walk(best_state(), committed_, frames_, path.data());
        return count;
    }

    /// Incremental mode: fix every frame more than `delay` frames behind the newest one, on the
    /// current best path, and prune all paths that disagree with it, so a committed frame never
    /// changes.  Frames before the first real one are committed as viterbi_skipped (WHY: a stream
    /// that starts with nobody in view must not fill the ring).
    /// @param[out] fixed  the newly committed frames' candidates, oldest first
    /// @return frames committed by this call (0 when none is due or `fixed` is too short)
    std::size_t commit(std::size_t delay, std::span<std::int32_t> fixed) noexcept {
        if (frames_ <= delay) return 0;
        const std::size_t upto = frames_ - delay;
        if (upto <= committed_) return 0;
        const std::size_t n = upto - committed_;
        if (fixed.size() < n) return 0;
        walk(best_state(), committed_, upto, fixed.data());
        // The newest real committed frame anchors every surviving path.
        std::size_t anchor = upto;
        for (std::size_t g = upto; g-- > committed_;)
            if (fixed[g - committed_] != viterbi_skipped) {
                anchor = g;
                break;
            }
        if (anchor < upto) {
            const auto anchor_state = static_cast<std::size_t>(fixed[anchor - committed_]);
            for (std::size_t j = 0; j < n_prev_; ++j)
                if (state_at(j, anchor) != anchor_state) cost_[j] = std::numeric_limits<float>::infinity();
        }
        committed_ = upto;
        return n;
    }

private:
    frame_record& record(std::size_t f) noexcept { return storage_[f % storage_.size()]; }
    const frame_record& record(std::size_t f) const noexcept { return storage_[f % storage_.size()]; }

    std::size_t best_state() const noexcept {
        std::size_t arg = 0;
        for (std::size_t i = 1; i < n_prev_; ++i)
            if (cost_[i] < cost_[arg]) arg = i;
        return arg;
    }

    // Follow the path that ends in `state` at the newest real frame; write the states of frames
    // [lo, hi) into out[0 .. hi-lo).
    void walk(std::size_t state, std::size_t lo, std::size_t hi, std::int32_t* out) const noexcept {
        bool have = n_prev_ > 0;
        for (std::size_t f = frames_; f-- > lo;) {
            const frame_record& r = record(f);
            const bool real = r.count > 0;
            if (f < hi) out[f - lo] = (real && have) ? static_cast<std::int32_t>(state) : viterbi_skipped;
            if (real && have) {
                const backpointer b = r.from[state];
                if (b == no_predecessor) have = false;
                else state = b;
            }
        }
    }

    // State at frame `anchor` (a real frame) of the path ending in `state` now.
    std::size_t state_at(std::size_t state, std::size_t anchor) const noexcept {
        for (std::size_t f = frames_; f-- > anchor + 1;) {
            const frame_record& r = record(f);
            if (r.count == 0) continue;
            const backpointer b = r.from[state];
            if (b == no_predecessor) return static_cast<std::size_t>(-1);
            state = b;
        }
        return state;
    }

    std::span<frame_record> storage_;
    std::size_t frames_ = 0;
    std::size_t n_prev_ = 0;
    std::size_t gap_ = 0;
    std::size_t committed_ = 0;
    float cost_[MaxCandidates] = {};
};

} // namespace silo
