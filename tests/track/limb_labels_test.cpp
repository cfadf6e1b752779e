// limb_labels: one left and one right through a clip whose answer is known - a synthetic side-view
// walk (legs and arms swinging in opposition), labels broken as the chain breaks them: a stretch
// exchanged (a limb jumping across the body), a crossing turned back (a bounce), and a gait that is
// not steady (where the stride rule must leave the labels alone).  The view cost is checked on its
// own: an exchange is free in a side view and costly from the front.
#include <doctest/doctest.h>

#include "silo/body/body_dimensions.hpp"
#include "silo/body/body_model.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/track/limb_labels.hpp"

#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <span>
#include <string_view>
#include <vector>

namespace {

using pp = silo::pose_parameter;
constexpr std::size_t d = silo::pose_parameter_count;

// Frame t of a walk seen from the side: legs swing by +-reach(t) radians about the hip, the arms
// the other way; a cycle of 34 frames (30 frames/s), 85 px per metre.
silo::pose_vector walk_pose(double t, double reach = 0.45, double yaw = std::numbers::pi / 2) {
    silo::pose_vector q = silo::rest_pose();
    const double ph = 2 * std::numbers::pi * t / 34.0, s = std::sin(ph);
    q[silo::index(pp::torso_yaw)] = yaw;
    q[silo::index(pp::l_hip_flexion)] = reach * s;
    q[silo::index(pp::r_hip_flexion)] = -reach * s;
    q[silo::index(pp::l_knee_flexion)] = 0.2 + 0.25 * std::max(0.0, std::sin(ph + 1.0));
    q[silo::index(pp::r_knee_flexion)] = 0.2 + 0.25 * std::max(0.0, -std::sin(ph + 1.0));
    q[silo::index(pp::l_shoulder_elevation)] = q[silo::index(pp::r_shoulder_elevation)] = -1.3;
    q[silo::index(pp::l_shoulder_forward)] = -0.35 * s;
    q[silo::index(pp::r_shoulder_forward)] = 0.35 * s;
    q[silo::index(pp::l_elbow_flexion)] = 0.3 + 0.2 * std::max(0.0, -s);
    q[silo::index(pp::r_elbow_flexion)] = 0.3 + 0.2 * std::max(0.0, s);
    q[silo::index(pp::image_tx)] = 240 - 2.5 * t;
    q[silo::index(pp::image_ty)] = 120;
    q[silo::index(pp::image_scale)] = 85;
    return q;
}

std::vector<double> as_rows(const std::vector<silo::pose_vector>& poses) {
    std::vector<double> rows(poses.size() * d);
    for (std::size_t f = 0; f < poses.size(); ++f)
        for (std::size_t j = 0; j < d; ++j) rows[f * d + j] = poses[f][int(j)];
    return rows;
}

// Per frame: 0 the group as in `ref`, 1 exchanged, -1 neither.
std::vector<int> labelling(const std::vector<double>& rows, const std::vector<silo::pose_vector>& ref, silo::limb_group g) {
    std::vector<int> out;
    for (std::size_t f = 0; f < ref.size(); ++f) {
        silo::pose_vector q;
        for (std::size_t j = 0; j < d; ++j) q[int(j)] = rows[f * d + j];
        if ((q - ref[f]).norm() < 1e-12) out.push_back(0);
        else if ((q - silo::swap_limbs(ref[f], g)).norm() < 1e-12) out.push_back(1);
        else out.push_back(-1);
    }
    return out;
}

std::size_t changes(const std::vector<int>& l) {
    std::size_t c = 0;
    for (std::size_t i = 1; i < l.size(); ++i) c += l[i] != l[i - 1];
    return c;
}

} // namespace

TEST_CASE("swap_limbs exchanges one group's sides and nothing else; twice is the pose again") {
    const silo::pose_vector q = walk_pose(5);
    for (const auto g : {silo::limb_group::legs, silo::limb_group::arms}) {
        const silo::pose_vector m = silo::swap_limbs(q, g);
        CHECK((silo::swap_limbs(m, g) - q).norm() == 0.0);
        CHECK((m - q).norm() > 0.1);
        for (std::size_t j = 0; j < d; ++j) {
            const std::string_view name = silo::pose_parameter_names[j];
            const bool leg = j >= std::size_t(silo::index(pp::l_hip_flexion)) && j <= std::size_t(silo::index(pp::r_foot_adduction));
            const bool arm = j >= std::size_t(silo::index(pp::l_shoulder_elevation)) && j <= std::size_t(silo::index(pp::r_wrist_deviation));
            if (!(g == silo::limb_group::legs ? leg : arm)) CHECK_MESSAGE(m[int(j)] == q[int(j)], name);
        }
    }
    CHECK(silo::swap_limbs(q, silo::limb_group::legs)[silo::index(pp::l_hip_flexion)] == q[silo::index(pp::r_hip_flexion)]);
    // exchange_limbs applies decide()'s bits: 0 nothing, 1 legs, 2 arms, 3 both.
    CHECK((silo::exchange_limbs(q, 0) - q).norm() == 0.0);
    CHECK((silo::exchange_limbs(q, 1) - silo::swap_limbs(q, silo::limb_group::legs)).norm() == 0.0);
    CHECK((silo::exchange_limbs(q, 2) - silo::swap_limbs(q, silo::limb_group::arms)).norm() == 0.0);
    CHECK((silo::exchange_limbs(q, 3) - silo::swap_limbs(silo::swap_limbs(q, silo::limb_group::legs), silo::limb_group::arms)).norm() == 0.0);
}

TEST_CASE("limb labels: the view cost is small where the view cannot tell the sides apart and large where it can") {
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    const silo::limb_label_options o;
    // One leg and one arm out to the side: seen from the side that is depth, from the front it is not.
    silo::pose_vector q = walk_pose(8);
    q[silo::index(pp::l_hip_abduction)] = 0.6;
    q[silo::index(pp::l_shoulder_elevation)] = -0.4;
    silo::pose_vector front = q;
    front[silo::index(pp::torso_yaw)] = 0.0;
    auto exchange_cost = [&](const silo::pose_vector& p, silo::limb_group g) {
        const auto chained = silo::detail::chained_points(dims, p, o.depth_weight);
        return silo::detail::label_frame(dims, p, chained[std::size_t(g)], g, o).unary[1];
    };
    for (const auto g : {silo::limb_group::legs, silo::limb_group::arms}) {
        const auto side_cost = exchange_cost(q, g);
        const auto front_cost = exchange_cost(front, g);
        CAPTURE(int(g));
        CHECK(front_cost > 100.0);            // pixels over the 6 points: the limbs' columns trade places
        CHECK(side_cost < 0.2 * front_cost);  // the side view sees the swing, not the spread
    }
    // The walk's own swing is in depth from the front: exchanging it costs little there either.
    const auto walk_front = exchange_cost(walk_pose(8, 0.45, 0.0), silo::limb_group::legs);
    CHECK(walk_front < 30.0);
}

TEST_CASE("limb labels: a stretch exchanged by the chain (a limb across the body) is put back") {
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    const std::size_t n = 90;
    std::vector<silo::pose_vector> truth(n), chained(n);
    for (std::size_t f = 0; f < n; ++f) {
        truth[f] = walk_pose(double(f));
        chained[f] = truth[f];
        if (f >= 22 && f < 40) chained[f] = silo::swap_limbs(chained[f], silo::limb_group::legs); // legs apart at 22 and 40
        if (f >= 59 && f < 76) chained[f] = silo::swap_limbs(chained[f], silo::limb_group::arms); // arms apart at 59 and 76
    }
    for (const std::size_t lag : {std::size_t(4), std::size_t(8), std::size_t(30)}) {
        CAPTURE(lag);
        std::vector<double> rows = as_rows(chained);
        std::vector<std::uint8_t> swapped(n, 0);
        const silo::relabel_report r = silo::relabel_limbs(dims, rows, n, {}, {}, lag, swapped);
        const auto legs = labelling(rows, truth, silo::limb_group::legs);
        // Both groups as the truth has them (the rest of the pose untouched), one labelling each.
        CHECK(r.swapped_legs == 18);
        CHECK(r.swapped_arms >= 16); // 59..75, 68 either way
        CHECK(r.swapped_arms <= 17);
        for (std::size_t f = 0; f < n; ++f) {
            CAPTURE(f);
            for (std::size_t j = 0; j < d; ++j) CHECK(rows[f * d + j] == doctest::Approx(truth[f][int(j)]).epsilon(1e-12));
            if (f != 68) // the arms pass each other at 68: both labellings are the same pose there
                CHECK(swapped[f] == ((f >= 22 && f < 40 ? 1 : 0) | (f >= 59 && f < 76 ? 2 : 0)));
        }
        CHECK(changes(legs) == 0);
    }
    // Frames not tracked are passed over: the same answer with every fifth frame left out.
    std::vector<double> rows = as_rows(chained);
    std::unique_ptr<bool[]> tracked(new bool[n]);
    for (std::size_t f = 0; f < n; ++f) tracked[f] = f % 5 != 3;
    silo::relabel_limbs(dims, rows, n, std::span<const bool>(tracked.get(), n));
    for (std::size_t f = 0; f < n; ++f) {
        CAPTURE(f);
        const silo::pose_vector& want = tracked[f] ? truth[f] : chained[f]; // untracked: left as they were
        for (std::size_t j = 0; j < d; ++j) CHECK(rows[f * d + j] == doctest::Approx(want[int(j)]).epsilon(1e-12));
    }
}

TEST_CASE("limb labels: in a steady walk a crossing the chain turned back is crossed; a step that is not steady is left") {
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    const std::size_t n = 110;
    // Smoothness off: the stride rule alone (a bounce that is smooth, as the chain's are after the fit).
    silo::limb_label_options strides_only;
    strides_only.legs = strides_only.arms = false;
    std::vector<silo::pose_vector> truth(n), chained(n);
    for (std::size_t f = 0; f < n; ++f) {
        truth[f] = walk_pose(double(f));
        // The crossing at frame 51 (the third) turned back: legs and arms exchanged after it, as a
        // library walk played backwards through the crossing would give them.
        chained[f] = f > 51 ? silo::swap_limbs(silo::swap_limbs(truth[f], silo::limb_group::legs), silo::limb_group::arms) : truth[f];
    }
    // The feet pass each other between frames 51 and 52: the exchange may start at either.
    auto mismatched = [&](const std::vector<double>& rows) {
        std::size_t m = 0;
        for (std::size_t f = 0; f < n; ++f) {
            silo::pose_vector q;
            for (std::size_t j = 0; j < d; ++j) q[int(j)] = rows[f * d + j];
            if ((q - truth[f]).norm() > 1e-9) {
                CHECK(f == 52);
                ++m;
            }
        }
        return m;
    };
    std::vector<double> rows = as_rows(chained);
    const silo::relabel_report r = silo::relabel_limbs(dims, rows, n, {}, strides_only, 8);
    CHECK(r.swapped_legs >= n - 53);
    CHECK(r.swapped_legs <= n - 52);
    CHECK(r.swapped_arms == r.swapped_legs);
    CHECK(mismatched(rows) <= 1);
    // With the smoothness rule too (the default), the same answer.
    rows = as_rows(chained);
    silo::relabel_limbs(dims, rows, n, {}, {}, 8);
    CHECK(mismatched(rows) <= 1);

    // Not steady: a long stride, a short one the other way, then the first foot in front again (a
    // dancer stepping with the same foot twice).  Nothing is exchanged.
    std::vector<silo::pose_vector> dance(n);
    for (std::size_t f = 0; f < n; ++f) {
        const double t = double(f);
        const double reach = f < 34 ? 0.5 : 0.2; // the strides are not alike
        silo::pose_vector q = walk_pose(t, reach);
        if (f > 51) q = silo::swap_limbs(q, silo::limb_group::legs);
        dance[f] = q;
    }
    rows = as_rows(dance);
    const silo::relabel_report rd = silo::relabel_limbs(dims, rows, n, {}, strides_only, 8);
    CHECK(rd.swapped_legs == 0);
    // The rule off: nothing at all.
    silo::limb_label_options off = strides_only;
    off.strides = false;
    rows = as_rows(chained);
    CHECK(silo::relabel_limbs(dims, rows, n, {}, off, 8).swapped_legs == 0);
}

TEST_CASE("limb_labeller decides each frame once, lag frames after it, as relabel_limbs does") {
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    const std::size_t n = 80, lag = 6;
    std::vector<silo::pose_vector> chained(n);
    for (std::size_t f = 0; f < n; ++f) {
        chained[f] = walk_pose(double(f));
        if (f >= 22 && f < 40) chained[f] = silo::swap_limbs(chained[f], silo::limb_group::legs);
    }
    std::vector<double> rows = as_rows(chained);
    std::vector<std::uint8_t> batch(n, 0);
    silo::relabel_limbs(dims, rows, n, {}, {}, lag, batch);
    silo::limb_labeller lab({}, lag);
    std::vector<std::uint8_t> online;
    for (std::size_t f = 0; f < n; ++f) {
        lab.push(dims, chained[f], f);
        CHECK(lab.pushed() == f + 1);
        while (lab.due()) online.push_back(lab.decide());
        CHECK(lab.pending() <= lag);
        CHECK(online.size() == (f + 1 > lag ? f + 1 - lag : 0));
    }
    while (lab.pending()) online.push_back(lab.decide());
    CHECK(online == batch);
}
