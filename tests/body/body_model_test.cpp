// Body model: rest posture, sign conventions of every joint, mirror symmetry,
// singularities outside the ranges, mass and inertia tables.
#include "support.hpp"

#include "silo/body/anthropometry.hpp"
#include "silo/body/body_dimensions.hpp"
#include "silo/body/body_model.hpp"
#include "silo/body/body_parts.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"

#include <cmath>
#include <iterator>
#include <numbers>
#include <random>
#include <set>
#include <string>

namespace {

using pp = silo::pose_parameter;
using poi = silo::point_of_interest;
constexpr double deg = std::numbers::pi / 180.0;

silo::body_pose_frames fk(const silo::pose_vector& q) {
    silo::body_pose_frames f;
    silo::forward_kinematics(silo::standard_body_dimensions(), q, f);
    return f;
}

silo::pose_vector with(pp p, double v) {
    silo::pose_vector q = silo::rest_pose();
    q[silo::index(p)] = v;
    return q;
}

Eigen::Vector3d pt(const silo::body_pose_frames& f, poi p) { return f.points[silo::index(p)]; }

} // namespace

TEST_CASE("body: the zero pose is the documented rest posture") {
    const silo::body_pose_frames f = fk(silo::rest_pose());
    // Head on top, then neck, chest, pelvis at the origin, hips, knees, ankles.
    CHECK(pt(f, poi::pelvis).norm() == 0.0);
    CHECK(pt(f, poi::head).y() > pt(f, poi::neck).y());
    CHECK(pt(f, poi::neck).y() > pt(f, poi::chest).y());
    CHECK(pt(f, poi::chest).y() > 0.0);
    for (std::size_t s = 0; s < 2; ++s) {
        const double side = s == 0 ? 1.0 : -1.0; // the performer's left is +X
        auto p = [&](poi base) { return f.points[silo::index(base) + s]; };
        CHECK(p(poi::l_hip).y() < 0.0);
        CHECK(p(poi::l_knee).y() < p(poi::l_hip).y());
        CHECK(p(poi::l_ankle).y() < p(poi::l_knee).y());
        CHECK(p(poi::l_toe).z() > p(poi::l_ankle).z()); // feet point forward (+Z)
        CHECK(p(poi::l_toe).y() < p(poi::l_ankle).y()); // and slightly down
        CHECK(side * p(poi::l_hip).x() > 0.0);
        CHECK(side * p(poi::l_shoulder).x() > 0.0);
        // Legs straight down, arms straight out sideways (T-pose).
        CHECK(p(poi::l_knee).x() == doctest::Approx(p(poi::l_hip).x()));
        CHECK(p(poi::l_ankle).x() == doctest::Approx(p(poi::l_hip).x()));
        CHECK(side * (p(poi::l_elbow).x() - p(poi::l_shoulder).x()) > 0.2);
        CHECK(side * (p(poi::l_hand).x() - p(poi::l_wrist).x()) > 0.05);
        CHECK(p(poi::l_hand).y() == doctest::Approx(p(poi::l_shoulder).y()));
        CHECK(p(poi::l_hand).z() == doctest::Approx(p(poi::l_shoulder).z()));
    }
    for (const Eigen::Matrix3d& r : f.rotation) CHECK((r - Eigen::Matrix3d::Identity()).norm() < 1e-15);
    // The stacked standard figure is about 1.75 m tall (de Leva's oblique lengths add ~3 cm).
    const double ankle_height = 0.039 * 1.75;
    const double height = pt(f, poi::head).y() - pt(f, poi::l_ankle).y() + ankle_height;
    MESSAGE("standard figure, head top to floor: " << height << " m");
    CHECK(height == doctest::Approx(1.75).epsilon(0.03));
}

TEST_CASE("body: parameter names and ranges are consistent") {
    std::set<std::string> names;
    for (std::string_view n : silo::pose_parameter_names) names.insert(std::string(n));
    CHECK(names.size() == silo::pose_parameter_count);
    CHECK(silo::pose_parameter_names[silo::index(pp::l_knee_flexion)] == "l_knee_flexion");
    CHECK(silo::pose_parameter_names[silo::index(pp::image_scale)] == "image_scale");
    for (std::size_t i = 0; i < silo::pose_parameter_count; ++i) {
        const silo::pose_parameter_info& info = silo::pose_parameter_table[i];
        CAPTURE(silo::pose_parameter_names[i]);
        CHECK(info.min < info.max);
        if (info.kind == silo::joint_kind::twist) {
            // A twist's range is shorter than a full turn, so each pose has one value in it.
            CHECK(info.max - info.min < 2.0 * std::numbers::pi);
        }
        if (info.kind == silo::joint_kind::swing) {
            // The exp-map singularity (|w| = 180 deg) stays at least 30 deg out of range.
            CHECK(silo::swing_limit(info.part) <= 150.0 * deg);
            CHECK(silo::swing_limit(info.part) > 0.0);
        }
    }
    CHECK(silo::pose_angle_count == 35);
}

TEST_CASE("body: every joint moves the way its name says") {
    const silo::body_pose_frames rest = fk(silo::rest_pose());
    auto moved = [&](pp p, double v, poi point) { return Eigen::Vector3d(pt(fk(with(p, v)), point) - pt(rest, point)); };
    // Torso: yaw + turns the body to its left (its front, +Z, towards +X).
    CHECK(pt(fk(with(pp::torso_yaw, 90 * deg)), poi::l_shoulder).z() < -0.1);
    CHECK(moved(pp::torso_pitch, 30 * deg, poi::neck).z() > 0.1);  // bends forward
    CHECK(moved(pp::torso_roll, 30 * deg, poi::neck).x() < -0.1);  // leans right (-X)
    CHECK(moved(pp::neck_flexion, 30 * deg, poi::head).z() > 0.05);
    CHECK(moved(pp::neck_lateral, 30 * deg, poi::head).x() < -0.05);
    CHECK(moved(pp::head_flexion, 30 * deg, poi::head).z() > 0.05);
    CHECK(moved(pp::head_lateral, 30 * deg, poi::head).x() < -0.05);
    // Twists turn the face (the head frame's +Z) to the left, +X.
    CHECK((fk(with(pp::head_twist, 30 * deg)).rotation[silo::index(silo::body_part::head)] * Eigen::Vector3d::UnitZ()).x() >
          0.4);
    CHECK((fk(with(pp::neck_twist, 30 * deg)).rotation[silo::index(silo::body_part::head)] * Eigen::Vector3d::UnitZ()).x() >
          0.4);
    for (std::size_t s = 0; s < 2; ++s) {
        CAPTURE(s);
        const double side = s == 0 ? 1.0 : -1.0; // +X is lateral for the left side
        auto p = [s](pp left) { return static_cast<pp>(silo::index(left) + (s == 0 ? 0 : 3)); };
        auto poi_s = [s](poi left) { return static_cast<poi>(silo::index(left) + s); };
        // Shoulder: elevation raises the arm, forward swings it to the front.
        CHECK(moved(p(pp::l_shoulder_elevation), 45 * deg, poi_s(poi::l_elbow)).y() > 0.1);
        CHECK(moved(p(pp::l_shoulder_forward), 45 * deg, poi_s(poi::l_elbow)).z() > 0.1);
        // Internal rotation with the elbow bent 90 deg turns the forearm down (from forward).
        silo::pose_vector q = silo::rest_pose();
        const int elbow = silo::index(s == 0 ? pp::l_elbow_flexion : pp::r_elbow_flexion);
        q[elbow] = 90 * deg;
        const silo::body_pose_frames bent = fk(q);
        CHECK(pt(bent, poi_s(poi::l_wrist)).z() > pt(bent, poi_s(poi::l_elbow)).z() + 0.2); // flexion: forward
        q[silo::index(p(pp::l_shoulder_twist))] = 60 * deg;
        CHECK(pt(fk(q), poi_s(poi::l_wrist)).y() < pt(bent, poi_s(poi::l_wrist)).y() - 0.1);
        // Pronation turns the thumb side (the forearm frame's +Z, forward at rest) downwards.
        q = silo::rest_pose();
        q[silo::index(s == 0 ? pp::l_forearm_pronation : pp::r_forearm_pronation)] = 60 * deg;
        const silo::body_part forearm = s == 0 ? silo::body_part::l_lower_arm : silo::body_part::r_lower_arm;
        CHECK((fk(q).rotation[silo::index(forearm)] * Eigen::Vector3d::UnitZ()).y() < -0.8);
        // Wrist: palmar flexion moves the hand down (palm down at rest), radial deviation forward.
        const pp wf = s == 0 ? pp::l_wrist_flexion : pp::r_wrist_flexion;
        const pp wd = s == 0 ? pp::l_wrist_deviation : pp::r_wrist_deviation;
        CHECK(moved(wf, 45 * deg, poi_s(poi::l_hand)).y() < -0.04);
        CHECK(moved(wd, 30 * deg, poi_s(poi::l_hand)).z() > 0.03);
        // Hip: flexion forward, abduction outwards, internal rotation turns a bent knee's foot outwards.
        const pp hf = s == 0 ? pp::l_hip_flexion : pp::r_hip_flexion;
        const pp ha = s == 0 ? pp::l_hip_abduction : pp::r_hip_abduction;
        const pp ht = s == 0 ? pp::l_hip_twist : pp::r_hip_twist;
        const pp kf = s == 0 ? pp::l_knee_flexion : pp::r_knee_flexion;
        CHECK(moved(hf, 45 * deg, poi_s(poi::l_knee)).z() > 0.2);
        CHECK(side * moved(ha, 30 * deg, poi_s(poi::l_knee)).x() > 0.1);
        CHECK(moved(kf, 60 * deg, poi_s(poi::l_ankle)).z() < -0.2); // knee flexion: shank backward
        q = silo::rest_pose();
        q[silo::index(kf)] = 90 * deg;
        const double ankle_x = pt(fk(q), poi_s(poi::l_ankle)).x();
        q[silo::index(ht)] = 30 * deg;
        CHECK(side * (pt(fk(q), poi_s(poi::l_ankle)).x() - ankle_x) > 0.1);
        // Foot: dorsiflexion lifts the toes, adduction turns them towards the midline.
        const pp df = s == 0 ? pp::l_ankle_dorsiflexion : pp::r_ankle_dorsiflexion;
        const pp fa = s == 0 ? pp::l_foot_adduction : pp::r_foot_adduction;
        CHECK(moved(df, 30 * deg, poi_s(poi::l_toe)).y() > 0.04);
        CHECK(side * moved(fa, 30 * deg, poi_s(poi::l_toe)).x() < -0.04);
    }
}

TEST_CASE("body: the same numbers on both sides give mirror images") {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    for (int trial = 0; trial < 50; ++trial) {
        silo::pose_vector q = silo::rest_pose();
        // Left arm 9-11, 15-16, 19-20; left leg 23-25, 29, 31-32: copy to the right.
        const int left[] = {9, 10, 11, 15, 16, 19, 20, 23, 24, 25, 29, 31, 32};
        const int right[] = {12, 13, 14, 17, 18, 21, 22, 26, 27, 28, 30, 33, 34};
        for (std::size_t i = 0; i < std::size(left); ++i) q[left[i]] = q[right[i]] = u(rng);
        q[silo::index(pp::l_elbow_flexion)] = q[silo::index(pp::r_elbow_flexion)] = std::abs(u(rng)) + 0.1;
        q[silo::index(pp::l_knee_flexion)] = q[silo::index(pp::r_knee_flexion)] = std::abs(u(rng)) + 0.1;
        const silo::body_pose_frames f = fk(q);
        for (std::size_t i = 0; i < silo::point_count; ++i) {
            const auto p = static_cast<poi>(i);
            const Eigen::Vector3d a = f.points[i];
            Eigen::Vector3d b = f.points[silo::index(silo::mirror(p))];
            b.x() = -b.x();
            CHECK((a - b).norm() < 1e-12);
        }
    }
}

TEST_CASE("body: masses sum to 1 and moments of inertia are positive") {
    double total = 0;
    for (std::size_t i = 0; i < silo::body_part_count; ++i) {
        const auto p = static_cast<silo::body_part>(i);
        total += silo::segment_inertia_table[i].mass_fraction;
        const Eigen::Vector3d moments = silo::principal_moments(p, 73.0, 1.741);
        CHECK(moments.minCoeff() > 0.0);
        CHECK(silo::scalar_moment(p, 73.0, 1.741) > 0.0);
    }
    CHECK(total == doctest::Approx(1.0).epsilon(1e-12));
    // de Leva's head segment (head and neck, 6.94%) is split between our head and neck.
    CHECK(silo::part_mass(silo::body_part::head, 1.0) + silo::part_mass(silo::body_part::neck, 1.0) ==
          doctest::Approx(0.0694));
    // Spot check against hand arithmetic: thigh, 73 kg, 1.741 m: m = 10.34 kg, r = 0.329 * 0.4222 m.
    const double thigh_sag = 0.1416 * 73.0 * std::pow(0.329 * 0.4222, 2);
    CHECK(silo::principal_moments(silo::body_part::l_upper_leg, 73.0, 1.741).x() == doctest::Approx(thigh_sag));
}

TEST_CASE("body: the image mapping puts the pelvis at (tx, ty) with y down") {
    silo::pose_vector q = silo::rest_pose();
    q[silo::index(pp::image_tx)] = 100;
    q[silo::index(pp::image_ty)] = 200;
    q[silo::index(pp::image_scale)] = 50;
    const silo::body_pose_frames f = fk(q);
    const Eigen::Vector2d pelvis = silo::to_image(pt(f, poi::pelvis), q);
    CHECK(pelvis.x() == doctest::Approx(100));
    CHECK(pelvis.y() == doctest::Approx(200));
    const Eigen::Vector2d head = silo::to_image(pt(f, poi::head), q);
    CHECK(head.y() < pelvis.y());                                  // up in the model is up in the image
    CHECK(silo::to_image(pt(f, poi::l_hand), q).x() > pelvis.x()); // front view: the performer's left on the right
}

TEST_CASE("body: forward_kinematics_update of one part's parameters gives forward_kinematics' numbers, to the bit") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    const silo::body_dimensions d = silo::standard_body_dimensions();
    for (int trial = 0; trial < 20; ++trial) {
        silo::pose_vector q = silo::pose_vector::Zero();
        for (int j = 0; j < int(silo::pose_parameter_count); ++j) q[j] = u(rng);
        silo::body_pose_frames base;
        silo::forward_kinematics(d, q, base);
        for (std::size_t j = 0; j < silo::pose_parameter_count; ++j) {
            const silo::pose_parameter_info& info = silo::pose_parameter_table[j];
            if (info.kind == silo::joint_kind::image) continue;
            std::uint32_t moved = 1u << silo::index(info.part); // the part and everything hanging from it
            for (std::size_t i = 0; i < silo::body_part_count; ++i)
                if (silo::body_part_parent[i] >= 0 && ((moved >> silo::body_part_parent[i]) & 1u)) moved |= 1u << i;
            silo::pose_vector q2 = q;
            q2[int(j)] += 0.01 + 0.1 * u(rng);
            silo::body_pose_frames full, upd = base;
            silo::forward_kinematics(d, q2, full);
            silo::forward_kinematics_update(d, q2, moved, upd);
            CAPTURE(j);
            bool same = true;
            for (std::size_t i = 0; i < silo::body_part_count; ++i)
                same = same && full.rotation[i] == upd.rotation[i] && full.proximal[i] == upd.proximal[i] && full.distal[i] == upd.distal[i];
            for (std::size_t k = 0; k < silo::point_count; ++k) same = same && full.points[k] == upd.points[k];
            CHECK(same);
        }
    }
}
