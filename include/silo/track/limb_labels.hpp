// silo/track/limb_labels.hpp - one left and one right through the clip: the
// legs and the arms relabelled where the chain let them change sides.
//
// What: a parallel view barely sees which leg (or arm) is the near one: in a
//   side view the two legs' silhouettes are the same either way round.  Per
//   frame and per limb group (legs: hips down; arms: shoulders down) there are
//   two labellings: the pose as chained, or with the group's left and right
//   joint angles exchanged (swap_limbs: the sign rule of pose_parameters.hpp
//   makes the same numbers the same motion on either side).  Two rules pick one:
//   1. Smoothness (a limb does not jump to the other side of the body): of all
//      labellings the one whose group points (knees, ankles, toes; elbows,
//      wrists, hands, relative to the pelvis) move most smoothly, the sum over
//      frames and points of |p(t+1) - 2 p(t) + p(t-1)| (pixels, depth at half
//      weight), plus what each exchange changes in the image (the view cost: the
//      exchanged points' distance from the chained ones taken as unordered l/r
//      pairs, zero where the view cannot tell the two apart).  A second-order
//      Viterbi over the 4 pairs of labellings of consecutive frames.
//   2. Strides alternate (a walk or a run): the chain may hand a crossing of the
//      legs over as a bounce, each leg turning back where they meet, smoothly, so
//      rule 1 cannot see it.  The ankles' spread along the body's forward axis
//      (metres, any view) says which foot is in front; in a steady gait (the last
//      two strides alternated, alike in reach and duration) a crossing zone that
//      ends with the same foot in front again, having come close, is a bounce,
//      and the legs (and arms, which swing with them) are exchanged after it.
//      Measured on the independent renderer's heavy side walk: 2 leg label
//      changes -> 0, 7.8 -> 4.9 px horizontal (docs/tracking-foreign.md).
//   Both run with a fixed lag (limb_labeller): a frame's labelling is decided
//   `lag` frames after it arrives, with what it has seen by then, and never
//   changes afterwards.
//   * limb_labeller: online, one frame at a time (frame_tracker);
//   * relabel_limbs(): batch, the same decisions over a whole clip (so a stream
//     and a batch run that chain the same path get the same labels).
// Input -> output: poses (38 parameters, camera-relative) -> the same poses,
//   some with a limb group's sides exchanged; which, per frame.
// Complexity: per frame 4 forward kinematics, 8 x 6 point distances and a walk
//   back over at most `lag` frames per look-ahead frame.
// Memory: limb_labeller holds two frames' points and max_lag + 3 frames of
//   back pointers and spreads (about 2 KB).  Nothing is allocated.
// Errors: none; frames not tracked are passed over (the change of velocity
//   across them is taken per frame of the gap).
#pragma once

#include "silo/body/body_dimensions.hpp"
#include "silo/body/body_model.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>

namespace silo {

enum class limb_group : std::uint8_t { legs = 0, arms = 1 };

/// The pose with the left and right joint angles of one limb group exchanged.
inline pose_vector swap_limbs(const pose_vector& q, limb_group g) noexcept {
    using pp = pose_parameter;
    constexpr std::pair<pp, pp> legs[] = {
        {pp::l_hip_flexion, pp::r_hip_flexion},   {pp::l_hip_abduction, pp::r_hip_abduction},
        {pp::l_hip_twist, pp::r_hip_twist},       {pp::l_knee_flexion, pp::r_knee_flexion},
        {pp::l_ankle_dorsiflexion, pp::r_ankle_dorsiflexion}, {pp::l_foot_adduction, pp::r_foot_adduction},
    };
    constexpr std::pair<pp, pp> arms[] = {
        {pp::l_shoulder_elevation, pp::r_shoulder_elevation}, {pp::l_shoulder_forward, pp::r_shoulder_forward},
        {pp::l_shoulder_twist, pp::r_shoulder_twist},         {pp::l_elbow_flexion, pp::r_elbow_flexion},
        {pp::l_forearm_pronation, pp::r_forearm_pronation},   {pp::l_wrist_flexion, pp::r_wrist_flexion},
        {pp::l_wrist_deviation, pp::r_wrist_deviation},
    };
    pose_vector m = q;
    if (g == limb_group::legs)
        for (const auto& [l, r] : legs) std::swap(m[index(l)], m[index(r)]);
    else
        for (const auto& [l, r] : arms) std::swap(m[index(l)], m[index(r)]);
    return m;
}

/// The pose with the groups named by `bits` exchanged (bit 0 legs, bit 1 arms: what
/// limb_labeller::decide() returns).
inline pose_vector exchange_limbs(pose_vector q, std::uint8_t bits) noexcept {
    if (bits & 1u) q = swap_limbs(q, limb_group::legs);
    if (bits & 2u) q = swap_limbs(q, limb_group::arms);
    return q;
}

struct limb_label_options {
    bool legs = true, arms = true;
    /// Weight of the view cost (what an exchange changes in the image) against the change of
    /// velocity.  WHY 1: both are pixels summed over the same 6 points (measured: a mean over the
    /// points instead, a sixth of the weight, let it exchange limbs a 45-degree view does see).
    double view_weight = 1.0;
    /// Weight of depth in the change of velocity.  WHY below 1: depth is the library's guess, not seen.
    double depth_weight = 0.5;
    /// Cost of an exchanged frame, pixels: only breaks ties (a side view seen from the other side)
    /// towards the chain's own labelling.
    double swap_bias_px = 0.01;
    /// Strides alternate (a walk, a run): where the legs come together and part again in the same
    /// order, the chain turned a crossing back, and the legs are exchanged from there on.  A spread
    /// (the two ankles' distance along the body's forward axis) counts as a stride at this many metres,
    bool strides = true;
    double stride_m = 0.2;
    /// and the legs came together when the spread fell to this fraction of the strides on both sides.
    double stride_close = 0.4;
    /// and only in a steady gait: the last two strides alike in reach to this fraction.
    double stride_steadiness = 0.7;
    bool stride_arms = true; ///< exchange the arms with the legs there (they swing with them)
};

/// A frame's group points (l, r for 3 joints) relative to the pelvis, image pixels (x, y down, depth).
struct limb_points {
    std::array<std::array<double, 3>, 6> p{}; // plain numbers: zeroed by {} (Eigen leaves its own uninitialised)
};

namespace detail {
inline constexpr std::array<std::array<point_of_interest, 6>, 2> limb_point_list = {{
    {point_of_interest::l_knee, point_of_interest::r_knee, point_of_interest::l_ankle, point_of_interest::r_ankle,
     point_of_interest::l_toe, point_of_interest::r_toe},
    {point_of_interest::l_elbow, point_of_interest::r_elbow, point_of_interest::l_wrist, point_of_interest::r_wrist,
     point_of_interest::l_hand, point_of_interest::r_hand},
}};

inline limb_points group_points(const body_pose_frames& fk, double s, limb_group g, double depth_weight) noexcept {
    limb_points out;
    for (std::size_t k = 0; k < 6; ++k) {
        const Eigen::Vector3d& m = fk.points[index(limb_point_list[static_cast<std::size_t>(g)][k])];
        out.p[k] = {s * m.x(), -s * m.y(), -s * m.z() * depth_weight};
    }
    return out;
}

/// Image distance between two labellings' points taken as unordered l/r pairs, summed over the 6
/// points (as the change of velocity is): zero where the view cannot tell the two apart.
inline double view_cost(const limb_points& a, const limb_points& b) noexcept {
    double sum = 0;
    for (std::size_t k = 0; k < 6; k += 2) {
        auto d2 = [](const std::array<double, 3>& u, const std::array<double, 3>& v) { return std::hypot(u[0] - v[0], u[1] - v[1]); };
        const double same = d2(a.p[k], b.p[k]) + d2(a.p[k + 1], b.p[k + 1]);
        const double cross = d2(a.p[k], b.p[k + 1]) + d2(a.p[k + 1], b.p[k]);
        sum += std::min(same, cross);
    }
    return sum;
}

/// Change of velocity h -> a -> b (pixels a frame, summed over the 6 points), the frames dt1 and dt2
/// apart (1 and 1: b - 2a + h).
inline double acceleration(const limb_points& h, const limb_points& a, const limb_points& b, double dt1 = 1, double dt2 = 1) noexcept {
    double sum = 0;
    for (std::size_t k = 0; k < 6; ++k) {
        double s2 = 0;
        for (std::size_t c = 0; c < 3; ++c) {
            const double v = (b.p[k][c] - a.p[k][c]) / dt2 - (a.p[k][c] - h.p[k][c]) / dt1;
            s2 += v * v;
        }
        sum += std::sqrt(s2);
    }
    return sum;
}

/// The ankles' spread along the body's forward axis (left minus right), metres: the sign says which
/// foot is in front, whatever the view.
inline double forward_spread(const body_dimensions& dims, pose_vector q) noexcept {
    q[index(pose_parameter::torso_yaw)] = 0.0;
    body_pose_frames fk;
    forward_kinematics(dims, q, fk);
    return fk.points[index(point_of_interest::l_ankle)].z() - fk.points[index(point_of_interest::r_ankle)].z();
}

/// Both labellings of one frame: points and unary cost.
struct labelled_frame {
    std::array<limb_points, 2> points;
    std::array<double, 2> unary{0, 0};
};

/// The chained pose's points of both groups from one forward kinematics.
inline std::array<limb_points, 2> chained_points(const body_dimensions& dims, const pose_vector& q, double depth_weight) noexcept {
    body_pose_frames fk;
    forward_kinematics(dims, q, fk);
    const double s = q[index(pose_parameter::image_scale)];
    return {group_points(fk, s, limb_group::legs, depth_weight), group_points(fk, s, limb_group::arms, depth_weight)};
}

/// @param chained  the group's points of q itself (chained_points)
inline labelled_frame label_frame(const body_dimensions& dims, const pose_vector& q, const limb_points& chained, limb_group g,
                                  const limb_label_options& o) noexcept {
    body_pose_frames fk_swapped;
    forward_kinematics(dims, swap_limbs(q, g), fk_swapped);
    labelled_frame f;
    f.points[0] = chained;
    f.points[1] = group_points(fk_swapped, q[index(pose_parameter::image_scale)], g, o.depth_weight);
    f.unary[1] = o.view_weight * view_cost(f.points[0], f.points[1]) + o.swap_bias_px;
    return f;
}
} // namespace detail

/// Online: the labelling with a fixed lag.  Tracked frames are pushed as they come; decide() fixes
/// the oldest undecided one (due() once `lag` more have been pushed; at the end of a stream, every
/// one left) as the best labelling of everything pushed so far that agrees with the decisions
/// already made, and it never changes afterwards.  relabel_limbs() makes the same calls over a clip.
class limb_labeller {
public:
    static constexpr std::size_t max_lag = 30;

    limb_labeller() noexcept = default;
    explicit limb_labeller(const limb_label_options& o, std::size_t lag = 8) noexcept { reset(o, lag); }
    void reset(const limb_label_options& o, std::size_t lag) noexcept {
        opt_ = o;
        lag_ = std::min(lag, max_lag);
        pushed_ = decided_ = last_frame_ = 0;
        dt_prev_ = 1;
        flipped_ = false;
        cur_ = prev_ = {};
        zone_frames_ = 0;
        zone_min_ = 1e300;
    }
    std::size_t lag() const noexcept { return lag_; }
    std::size_t pushed() const noexcept { return pushed_; }
    std::size_t decided() const noexcept { return decided_; }

    /// The next tracked frame's pose (the chain's), `frame` its number in the clip (increasing: the
    /// frames between are not tracked).  The labeller numbers the frames it decides by push order.
    void push(const body_dimensions& dims, const pose_vector& q, std::size_t frame) noexcept {
        if (pushed_ > 0 && frame <= last_frame_) frame = last_frame_ + 1;
        const double dt = pushed_ > 0 ? double(frame - last_frame_) : 1.0;
        // One forward kinematics of the chained pose for both groups (its frames do not stay on the
        // stack while the exchanged poses' are computed: a microcontroller's stack is small).
        const std::array<limb_points, 2> chained =
            opt_.legs || opt_.arms ? detail::chained_points(dims, q, opt_.depth_weight) : std::array<limb_points, 2>{};
        for (std::size_t gi = 0; gi < 2; ++gi) {
            group_state& g = groups_[gi];
            if (!enabled(gi)) continue;
            const detail::labelled_frame cur = detail::label_frame(dims, q, chained[gi], static_cast<limb_group>(gi), opt_);
            std::array<std::uint8_t, 4>& back = g.back[pushed_ % ring];
            if (pushed_ == 0) {
                for (int k = 0; k < 4; ++k) g.cost[k] = k < 2 ? cur.unary[k] : inf; // pair (fake 0, c)
            } else {
                double next[4];
                for (int b = 0; b < 2; ++b)
                    for (int c = 0; c < 2; ++c) {
                        double best = inf;
                        std::uint8_t arg = 0;
                        for (int a = 0; a < 2; ++a) {
                            double e = g.cost[2 * a + b];
                            if (!(e < inf)) continue;
                            if (pushed_ >= 2) e += detail::acceleration(g.hist[0].points[a], g.hist[1].points[b], cur.points[c], dt_prev_, dt);
                            if (e < best) {
                                best = e;
                                arg = static_cast<std::uint8_t>(a);
                            }
                        }
                        next[2 * b + c] = best < inf ? best + cur.unary[c] : inf;
                        back[2 * b + c] = arg;
                    }
                for (int k = 0; k < 4; ++k) g.cost[k] = next[k];
            }
            g.hist[0] = g.hist[1];
            g.hist[1] = cur;
        }
        // Exchanging the legs' angles negates the spread (the hips sit side by side).
        spread_[pushed_ % ring] = opt_.strides ? detail::forward_spread(dims, q) : 0.0;
        dt_prev_ = dt;
        last_frame_ = frame;
        ++pushed_;
    }

    /// Frames pushed but not decided.
    std::size_t pending() const noexcept { return pushed_ - decided_; }
    /// Whether the oldest undecided frame is due (lag frames behind the newest).
    bool due() const noexcept { return pending() > lag_; }

    /// Decide the oldest undecided frame.  @return bit 0 its legs exchanged, bit 1 its arms
    std::uint8_t decide() noexcept {
        if (pending() == 0) return 0;
        const std::size_t f = decided_;
        std::uint8_t out = 0;
        int best_legs = -1;
        for (std::size_t gi = 0; gi < 2; ++gi) {
            if (!enabled(gi)) continue;
            group_state& g = groups_[gi];
            int best = 0;
            for (int k = 1; k < 4; ++k)
                if (g.cost[k] < g.cost[best]) best = k;
            const int label = label_at(g, best, f);
            if (label) out |= static_cast<std::uint8_t>(1u << gi);
            for (int k = 0; k < 4; ++k) // paths that disagree with the decision are dropped
                if (g.cost[k] < inf && label_at(g, k, f) != label) g.cost[k] = inf;
            if (gi == 0) best_legs = best;
        }
        if (opt_.strides) out ^= stride_step(f, (out & 1u) != 0, best_legs);
        ++decided_;
        return out;
    }

private:
    static constexpr std::size_t ring = max_lag + 3;
    static constexpr double inf = 1e300;
    struct group_state {
        double cost[4] = {0, 0, 0, 0};                   // pair states (s(t-1), s(t)) of the newest frame t
        std::array<detail::labelled_frame, 2> hist{};    // frames t-1, t
        std::array<std::array<std::uint8_t, 4>, ring> back{}; // per frame: s(t-2) given the pair
    };
    bool enabled(std::size_t gi) const noexcept { return gi == 0 ? opt_.legs : opt_.arms; }

    // The stride rule at frame f (its smoothness label `exchanged`; the frames after it on the
    // current best path `best`).  A spread of at least stride_m is a stride; between two strides the
    // feet are crossing (the zone).  A zone that ends in a stride on the same side as the one before
    // it, having come within stride_close of it, is a crossing the chain turned back: the legs are
    // exchanged after the zone's closest frame.  Decided with the look-ahead there is (a zone longer
    // than the lag is left as it is).  @return the bits to exchange on top of the smoothness labels.
    std::uint8_t stride_step(std::size_t f, bool exchanged, int best) noexcept {
        auto spread = [&](std::size_t t, bool ex) { return (ex ? -1.0 : 1.0) * (flipped_ ? -1.0 : 1.0) * spread_[t % ring]; };
        const std::uint8_t mine = flipped_ ? static_cast<std::uint8_t>(opt_.stride_arms ? 3u : 1u) : 0u;
        const double s = spread(f, exchanged), a = std::abs(s);
        if (a >= opt_.stride_m) { // a stride: the side the feet are on
            if (cur_.frames == 0 || (s > 0) != (cur_.peak > 0)) { // a new stride (after a zone)
                if (cur_.frames > 0) prev_ = cur_;
                cur_ = {s, 0, zone_frames_};
            }
            if (a > std::abs(cur_.peak)) cur_.peak = s;
            ++cur_.frames;
            zone_frames_ = 0;
            zone_min_ = 1e300;
            return mine;
        }
        ++zone_frames_;
        // A steady gait so far: the last two strides alternated, alike in reach and duration, the
        // last one's zone short.  Only then is a stride on the same side a crossing turned back (a
        // dancer may well step with the same foot twice).
        const bool steady = cur_.frames > 0 && prev_.frames > 0 && (cur_.peak > 0) != (prev_.peak > 0) &&
                            std::min(std::abs(cur_.peak), std::abs(prev_.peak)) >= opt_.stride_steadiness * std::max(std::abs(cur_.peak), std::abs(prev_.peak)) &&
                            std::min(cur_.frames, prev_.frames) * 2 >= std::max(cur_.frames, prev_.frames) &&
                            cur_.zone_before <= cur_.frames && zone_frames_ <= cur_.frames;
        bool bounce = false;
        if (steady && a <= zone_min_) {
            for (std::size_t t = f + 1; t < pushed_; ++t) {
                const bool ex = best >= 0 && enabled(0) ? label_at(groups_[0], best, t) != 0 : false;
                const double v = spread(t, ex), av = std::abs(v);
                if (av < a) break; // f is not the zone's closest frame
                if (av >= opt_.stride_m) { // the zone ends: same side as before, and came close?
                    bounce = (v > 0) == (cur_.peak > 0) && a <= opt_.stride_close * std::min(av, std::abs(cur_.peak));
                    break;
                }
            }
        }
        zone_min_ = std::min(zone_min_, a);
        if (bounce) { // the frames after f: the other foot in front, and this zone is a crossing now
            flipped_ = !flipped_;
            zone_min_ = -1.0;
        }
        return mine;
    }

    // Label of frame f on the path ending in pair state k at the newest frame.
    int label_at(const group_state& g, int k, std::size_t f) const noexcept {
        std::size_t t = pushed_ - 1;
        int b = k / 2, c = k % 2;
        while (t > f) {
            if (t == f + 1) return b;
            const int a = g.back[t % ring][static_cast<std::size_t>(2 * b + c)];
            c = b;
            b = a;
            --t;
        }
        return c;
    }

    limb_label_options opt_{};
    std::size_t lag_ = 8, pushed_ = 0, decided_ = 0, last_frame_ = 0;
    double dt_prev_ = 1;
    std::array<group_state, 2> groups_{};
    std::array<double, ring> spread_{}; // per frame: the chain pose's forward spread
    bool flipped_ = false;              // the stride rule exchanged the legs from here on
    struct stride {
        double peak = 0;             // signed: the largest spread of the stride
        std::size_t frames = 0;      // its length
        std::size_t zone_before = 0; // frames of the crossing before it
    };
    stride cur_{}, prev_{};             // the last two strides
    std::size_t zone_frames_ = 0;       // frames since the last stride
    double zone_min_ = 1e300;           // the smallest spread since the last stride
};

struct relabel_report {
    std::size_t swapped_legs = 0, swapped_arms = 0; ///< frames whose group was exchanged
};

/// Batch: every tracked frame's legs and arms relabelled as limb_labeller decides them with `lag`
/// frames of look-ahead, counting every frame (tracked or not) as frame_tracker does, so a stream
/// whose chain commits the batch path (a delay longer than the clip) gets exactly these poses.
/// @param poses    n x 38, row-major; changed in place
/// @param tracked  per frame: false = not tracked (passed over), empty = all tracked
/// @param swapped  optional, n entries: bit 0 legs exchanged, bit 1 arms
inline relabel_report relabel_limbs(const body_dimensions& dims, std::span<double> poses, std::size_t n, std::span<const bool> tracked,
                                    const limb_label_options& o = {}, std::size_t lag = 8,
                                    std::span<std::uint8_t> swapped = {}) noexcept {
    constexpr std::size_t d = pose_parameter_count;
    relabel_report rep;
    if (poses.size() < n * d) return rep;
    for (std::size_t i = 0; i < swapped.size() && i < n; ++i) swapped[i] = 0;
    auto pose_at = [&](std::size_t f) {
        pose_vector q;
        for (std::size_t j = 0; j < d; ++j) q[static_cast<int>(j)] = poses[f * d + j];
        return q;
    };
    auto is_tracked = [&](std::size_t f) { return tracked.empty() || tracked[f]; };
    limb_labeller lab(o, lag);
    std::size_t released = 0; // frames [0, released) are decided
    auto release = [&] {
        const std::size_t f = released++;
        if (!is_tracked(f)) return;
        const std::uint8_t s = lab.decide();
        if (!s) return;
        rep.swapped_legs += s & 1u;
        rep.swapped_arms += (s >> 1) & 1u;
        const pose_vector q = exchange_limbs(pose_at(f), s);
        for (std::size_t j = 0; j < d; ++j) poses[f * d + j] = q[static_cast<int>(j)];
        if (f < swapped.size()) swapped[f] = s;
    };
    for (std::size_t f = 0; f < n; ++f) {
        if (is_tracked(f)) lab.push(dims, pose_at(f), f);
        while (f + 1 - released > lab.lag()) release();
    }
    while (released < n) release();
    return rep;
}

} // namespace silo
