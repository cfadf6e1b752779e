// silo/track/second_order_viterbi.hpp - the chain with two-frame memory that
// Delta(2) needs (paper §2.3, Eq. 5).
//
// What: minimises  sum_i zeta_i(c_i) + sum_i D1(c_{i-1}, c_i) + sum_i D2(c_{i-2}, c_{i-1}, c_i)
//   exactly, by dynamic programming over PAIR states (c_{i-1}, c_i): the cost
//   of pair (a, b) at frame i is zeta(b) + D1(a, b) + min_h [cost(h, a) at i-1
//   + D2(h, a, b)].  WHY: a change in velocity (D2) tells a leg that swings on
//   through a crossing from one that bounces back - the left-right swap a
//   first-order chain cannot see, since both have the same displacement.
//   The second frame of the clip (no h yet) uses D1 only.  A skipped frame
//   breaks the velocity: the next real frame restarts from single states
//   (D1 over the gap; D2 only over two unbroken one-frame steps).
// Input -> output: per frame n <= MaxCandidates unary costs, callables
//   d1(a, b, gap) and d2(h, a, b) -> candidate index per frame.
// Batch or incremental, as viterbi.hpp: the caller's frame records are a
//   ring; commit(delay) fixes the frames more than `delay` behind the newest on
//   the current best path and prunes every pair state whose path disagrees
//   with it at the newest committed real frame (the PAIR there, since a pair
//   state's past is fixed by its back-pointers), so committed frames never change.
// Complexity: O(n^3) d2 calls per frame at worst (n = 60: 216k), fewer in practice: the
//   predecessors are tried cheapest first and the scan stops where their cost alone loses;
//   commit O(n^2 x delay).
//   Memory: caller storage, storage_bytes(window, capacity): window x capacity^2
//   back-pointers (1 byte each while MaxCandidates < 255, else 2) and
//   2 x capacity^2 + capacity floats of pair costs, where capacity <= MaxCandidates
//   is the most candidates a frame will have (the tracker's 2 x hits, not the
//   template's bound: 60 candidates and a 14-frame window are 82 KB, where
//   MaxCandidates = 128 took 590 KB); nothing is allocated.
// Errors: viterbi_status (shared with viterbi.hpp).
#pragma once

#include "silo/base/insertion_sort.hpp"
#include "silo/track/viterbi.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <new>
#include <span>
#include <type_traits>

namespace silo {

template <std::size_t MaxCandidates>
class second_order_viterbi {
    static_assert(MaxCandidates > 0 && MaxCandidates < 65535, "back-pointers are 16-bit at most");

public:
    /// Back-pointers name a candidate of frame i-2: one byte while every index and `none` fit.
    using backpointer = std::conditional_t<(MaxCandidates < 255), std::uint8_t, std::uint16_t>;
    static constexpr backpointer none = static_cast<backpointer>(~backpointer{0});

    /// Caller bytes for a window of `frames` frame records of frames with at most `capacity`
    /// (<= MaxCandidates) candidates.
    static constexpr std::size_t storage_bytes(std::size_t frames, std::size_t capacity = MaxCandidates) noexcept {
        return alignof(float) - 1 + (2 * capacity * capacity + capacity) * sizeof(float) + frames * record_bytes(capacity);
    }

    /// @param[in] storage   storage_bytes(frames, capacity) caller bytes (any alignment)
    /// @param[in] frames    frame records: >= the clip length in batch mode, >= delay + 1 in incremental mode
    /// @param[in] capacity  most candidates a frame may have (<= MaxCandidates); push() refuses more
    second_order_viterbi(std::span<std::byte> storage, std::size_t frames, std::size_t capacity = MaxCandidates) noexcept {
        if (capacity > MaxCandidates || storage.size() < storage_bytes(frames, capacity)) return; // unusable: capacity() == 0
        std::byte* p = storage.data();
        p += (alignof(float) - reinterpret_cast<std::uintptr_t>(p) % alignof(float)) % alignof(float);
        cap_ = capacity;
        cost_ = reinterpret_cast<float*>(p);
        next_ = cost_ + cap_ * cap_;
        single_cost_ = next_ + cap_ * cap_;
        records_ = reinterpret_cast<std::byte*>(single_cost_ + cap_);
        frames_cap_ = frames;
        for (std::size_t i = 0; i < cap_ * cap_; ++i) cost_[i] = next_[i] = 0.0f;
        for (std::size_t i = 0; i < cap_; ++i) single_cost_[i] = 0.0f;
        for (std::size_t f = 0; f < frames; ++f) ::new (static_cast<void*>(records_ + f * record_bytes(cap_))) record_header{};
    }
    second_order_viterbi(const second_order_viterbi&) = delete;
    second_order_viterbi& operator=(const second_order_viterbi&) = delete;

    void reset() noexcept {
        frames_ = 0;
        committed_ = 0;
        n_prev_ = n_prev2_ = 0;
        gap_ = 0;
        single_ = true;
        pair_gap_ = false;
    }
    std::size_t frames() const noexcept { return frames_; }
    std::size_t committed_frames() const noexcept { return committed_; } ///< fixed by commit()
    std::size_t capacity() const noexcept { return frames_cap_; }        ///< frame records
    std::size_t candidate_capacity() const noexcept { return cap_; }

    template <class D1, class D2>
    viterbi_status push(std::span<const float> unary, D1&& d1, D2&& d2) {
        const std::size_t n = unary.size();
        constexpr float inf = std::numeric_limits<float>::infinity();
        if (n > cap_) return viterbi_status::too_many_candidates;
        if (n == 0) return viterbi_status::no_candidates;
        if (frames_ - committed_ + 1 > frames_cap_) return viterbi_status::capacity_exceeded;
        record_ref rec = record(frames_);
        rec.header().count = static_cast<std::uint16_t>(n);
        rec.header().restarted = 0;
        const std::size_t M = cap_;
        if (n_prev_ == 0) {
            // First real frame (or first after a reset): single states.
            for (std::size_t b = 0; b < n; ++b) single_cost_[b] = unary[b];
            single_ = true;
        } else if (single_ || gap_ > 0) {
            // Previous frame holds single states (clip start) or a gap broke the velocity:
            // pair (a, b) = single(a) + D1 over the gap.
            const std::size_t gap = gap_ + 1;
            // With a gap after pair states, collapse them to singles first.
            if (!single_) {
                rec.header().restarted = 1;
                for (std::size_t a = 0; a < n_prev_; ++a) {
                    float best = inf;
                    backpointer arg = none;
                    for (std::size_t h = 0; h < n_prev2_; ++h)
                        if (cost_[h * M + a] < best) {
                            best = cost_[h * M + a];
                            arg = static_cast<backpointer>(h);
                        }
                    single_cost_[a] = best;
                    rec.restart()[a] = arg;
                }
            }
            for (std::size_t a = 0; a < n_prev_; ++a)
                for (std::size_t b = 0; b < n; ++b) {
                    next_[a * M + b] = single_cost_[a] + unary[b] + static_cast<float>(d1(a, b, gap));
                    rec.from()[a * M + b] = none;
                }
            std::copy(next_, next_ + M * M, cost_);
            pair_gap_ = gap > 1;
            single_ = false;
        } else {
            // D2 needs two unbroken steps; after a gap the first step's velocity is not one frame's.
            const bool use_d2 = !pair_gap_;
            // The predecessors h of each a, cheapest pair cost first: since d2 >= 0, the scan for
            // pair (a, b) stops at the first h whose cost alone exceeds the best total found.  The
            // scan in index order skipped such h one by one; this one stops, and meets the best
            // total sooner.  Measured on the held-out walk's second pass (40 states): 2% of the
            // chain's instructions (BENCHMARKS.md, issue 18's speed).  The result is the same argmin
            // as a scan in index order: the least total, ties to the lowest h.
            backpointer order[MaxCandidates];
            for (std::size_t a = 0; a < n_prev_; ++a) {
                std::size_t m = 0;
                for (std::size_t h = 0; h < n_prev2_; ++h)
                    if (cost_[h * M + a] < inf) order[m++] = static_cast<backpointer>(h);
                const float* col = cost_ + a;
                insertion_sort(order, m, [&](backpointer x, backpointer y) {
                    const float cx = col[std::size_t(x) * M], cy = col[std::size_t(y) * M];
                    return cx < cy || (cx == cy && x < y);
                });
                for (std::size_t b = 0; b < n; ++b) {
                    float best = inf;
                    backpointer arg = none;
                    for (std::size_t k = 0; k < m; ++k) {
                        const std::size_t h = order[k];
                        const float c = col[h * M];
                        if (c > best) break; // d2 >= 0: neither this h nor any after it can win
                        const float t = use_d2 ? c + static_cast<float>(d2(h, a, b)) : c;
                        if (t < best || (t == best && h < arg)) {
                            best = t;
                            arg = static_cast<backpointer>(h);
                        }
                    }
                    next_[a * M + b] = best + unary[b] + static_cast<float>(d1(a, b, std::size_t{1}));
                    rec.from()[a * M + b] = arg;
                }
            }
            std::copy(next_, next_ + M * M, cost_);
            pair_gap_ = false;
        }
        n_prev2_ = n_prev_;
        n_prev_ = n;
        gap_ = 0;
        ++frames_;
        return viterbi_status::ok;
    }

    viterbi_status push_skip() noexcept {
        if (frames_ - committed_ + 1 > frames_cap_) return viterbi_status::capacity_exceeded;
        record(frames_).header().count = 0;
        ++gap_;
        ++frames_;
        return viterbi_status::ok;
    }

    /// Back-track the best path over the uncommitted frames [committed_frames(), frames()) (batch:
    /// every frame).  @param[out] path  frames() - committed_frames() entries (viterbi_skipped for
    /// skipped frames).  @return entries written (0 if `path` is too short or nothing is pending)
    std::size_t decode(std::span<std::int32_t> path) const noexcept {
        const std::size_t count = frames_ - committed_;
        if (count == 0 || path.size() < count) return 0;
        if (n_prev_ == 0) {
            std::fill(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(count), viterbi_skipped);
            return count;
        }
        const end_state e = best_end();
        walk(e, committed_, frames_, path.data(), frames_);
        return count;
    }

    /// Incremental mode: fix every frame more than `delay` frames behind the newest one, on the
    /// current best path, and prune every state whose path disagrees with it, so a committed frame
    /// never changes.  Frames before the first real one are committed as viterbi_skipped.
    /// @param[out] fixed  the newly committed frames' candidates, oldest first
    /// @return frames committed by this call (0 when none is due or `fixed` is too short)
    std::size_t commit(std::size_t delay, std::span<std::int32_t> fixed) noexcept {
        if (frames_ <= delay) return 0;
        const std::size_t upto = frames_ - delay;
        if (upto <= committed_) return 0;
        const std::size_t n = upto - committed_;
        if (fixed.size() < n) return 0;
        if (n_prev_ == 0) {
            std::fill(fixed.begin(), fixed.begin() + static_cast<std::ptrdiff_t>(n), viterbi_skipped);
            committed_ = upto;
            return n;
        }
        const end_state best = best_end();
        const at_frame want = walk(best, committed_, upto, fixed.data(), newest_real_below(upto));
        if (want.frame < upto) {
            // Every surviving state must reach the anchor frame with the same pair (or single).
            constexpr float inf = std::numeric_limits<float>::infinity();
            if (single_) {
                for (std::size_t b = 0; b < n_prev_; ++b)
                    if (!same(walk({0, b, false}, frames_, frames_, nullptr, want.frame), want)) single_cost_[b] = inf;
            } else {
                for (std::size_t a = 0; a < n_prev2_; ++a)
                    for (std::size_t b = 0; b < n_prev_; ++b) {
                        float& c = cost_[a * cap_ + b];
                        if (c < inf && !same(walk({a, b, true}, frames_, frames_, nullptr, want.frame), want)) c = inf;
                    }
            }
        }
        committed_ = upto;
        return n;
    }

private:
    // A path's end: the newest real frame holds `cur`; when prev_valid, the real frame before it holds `prev`.
    struct end_state {
        std::size_t prev = 0, cur = 0;
        bool prev_valid = false;
    };
    // Where a path passes a given real frame (frame stays -1 when it does not).
    struct at_frame {
        std::size_t frame = static_cast<std::size_t>(-1);
        std::size_t prev = 0, cur = 0;
        bool prev_valid = false;
    };
    static bool same(const at_frame& x, const at_frame& y) noexcept {
        return x.frame == y.frame && x.cur == y.cur && x.prev_valid == y.prev_valid && (!x.prev_valid || x.prev == y.prev);
    }

    // One frame of back-pointers, in the caller's bytes: a header, then for pair (a, b) =
    // a * capacity + b the candidate h of frame i-2 on the best path into it (none when the pair
    // starts a path), then, when restarted, the best h of frame i-2 for each a of frame i-1.
    struct record_header {
        std::uint16_t count = 0;     ///< candidates in this frame; 0 for a skipped frame
        std::uint16_t restarted = 0; ///< 1: pairs were built from the previous real frame's collapsed pairs (a gap)
    };
    static constexpr std::size_t record_bytes(std::size_t capacity) noexcept {
        const std::size_t b = sizeof(record_header) + (capacity * capacity + capacity) * sizeof(backpointer);
        return (b + alignof(record_header) - 1) / alignof(record_header) * alignof(record_header);
    }
    template <class Byte>
    struct basic_record_ref {
        Byte* p;
        std::size_t cap;
        auto& header() const noexcept { return *std::launder(reinterpret_cast<std::conditional_t<std::is_const_v<Byte>, const record_header, record_header>*>(p)); }
        auto* from() const noexcept {
            return reinterpret_cast<std::conditional_t<std::is_const_v<Byte>, const backpointer, backpointer>*>(p + sizeof(record_header));
        }
        auto* restart() const noexcept { return from() + cap * cap; }
    };
    using record_ref = basic_record_ref<std::byte>;
    using const_record_ref = basic_record_ref<const std::byte>;

    record_ref record(std::size_t f) noexcept { return {records_ + (f % frames_cap_) * record_bytes(cap_), cap_}; }
    const_record_ref record(std::size_t f) const noexcept { return {records_ + (f % frames_cap_) * record_bytes(cap_), cap_}; }

    std::size_t newest_real_below(std::size_t upto) const noexcept {
        for (std::size_t f = upto; f-- > committed_;)
            if (record(f).header().count > 0) return f;
        return static_cast<std::size_t>(-1);
    }

    end_state best_end() const noexcept {
        end_state e;
        if (single_) {
            for (std::size_t j = 1; j < n_prev_; ++j)
                if (single_cost_[j] < single_cost_[e.cur]) e.cur = j;
            return e;
        }
        float best = std::numeric_limits<float>::infinity();
        for (std::size_t i = 0; i < n_prev2_; ++i)
            for (std::size_t j = 0; j < n_prev_; ++j)
                if (cost_[i * cap_ + j] < best) {
                    best = cost_[i * cap_ + j];
                    e = {i, j, true};
                }
        return e;
    }

    // Walk back from the newest frame along the path ending in `e`, down to frame `lo`: write the
    // states of frames [lo, hi) into out[0 .. hi-lo) (when out), and return where the path passes
    // real frame `anchor` (stopping there when nothing below it is to be written).
    at_frame walk(end_state e, std::size_t lo, std::size_t hi, std::int32_t* out, std::size_t anchor) const noexcept {
        at_frame seen;
        std::size_t cur = e.cur, prev = e.prev;
        bool prev_valid = e.prev_valid, have = true;
        for (std::size_t f = frames_; f-- > 0;) {
            if (f < lo && f < anchor) break; // nothing left to write or to find (older records may be reused)
            const const_record_ref r = record(f);
            if (r.header().count == 0 || !have) {
                if (out && f >= lo && f < hi) out[f - lo] = viterbi_skipped;
                continue;
            }
            if (out && f >= lo && f < hi) out[f - lo] = static_cast<std::int32_t>(cur);
            if (f == anchor) seen = {f, prev, cur, prev_valid};
            if (!prev_valid) {
                have = false; // nothing before the first real frame of the path
                continue;
            }
            const backpointer h = r.from()[prev * cap_ + cur];
            if (h != none) {
                cur = prev;
                prev = h;
            } else if (r.header().restarted && r.restart()[prev] != none) {
                cur = prev;
                prev = r.restart()[cur];
            } else {
                cur = prev;
                prev_valid = false;
            }
        }
        return seen;
    }

    std::size_t cap_ = 0, frames_cap_ = 0;
    float* cost_ = nullptr;        ///< cap^2: cost of pair (h, a) of the newest two real frames at h * cap + a
    float* next_ = nullptr;        ///< cap^2: the pairs being built
    float* single_cost_ = nullptr; ///< cap
    std::byte* records_ = nullptr; ///< frames_cap_ records of record_bytes(cap_)
    std::size_t frames_ = 0, committed_ = 0, n_prev_ = 0, n_prev2_ = 0, gap_ = 0;
    bool single_ = true;
    bool pair_gap_ = false; ///< the newest pair states span a gap
};

} // namespace silo
