// ASF/AMC reader: the shared CMU files, their BVH twins, invalid inputs, BVH round trip.
//
// The BVH twins are independent conversions of the same trials, so matching
// them checks the rotation conventions (dof order, axis order, C*R*C^T):
//   * cgspeed-mb (02_01, 01_01, 05_20): BVH frame k+1 is AMC frame k, same units.
//     Its joints sit at the START of the CMU bone whose rotation they carry
//     (LeftUpLeg = lfemur, ...).  The converter drops the thorax and the wrist
//     lengths (Neck/LeftShoulder/RightShoulder have OFFSET 0 from Spine1,
//     LeftFingerBase/LThumb OFFSET 0 from LeftHand), so points above the thorax
//     are compared as world bone vectors (child - parent), and the dropped
//     vectors are checked to have exactly the dropped bone's length.
//   * mb75-asfnames (16_15): ASF names, centimetres = units * 2.54/0.45, same
//     frame count.  MotionBuilder kept rotation keys on every 4th frame only
//     (30 Hz) and interpolated between them, so the exact comparison is on
//     frames 0, 4, 8, ...; the other frames are reported, not required.
#include "support.hpp"

#include "silo/io/asf_amc.hpp"
#include "silo/io/bvh.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace silo::io;

namespace {

fs::path mocap_dir() {
    const fs::path s = silo::test::shared_dir();
    return s.empty() ? s : s / "data" / "mocap";
}

fs::path bundled(const std::string& name) { return silo::test::data_dir() / "asf_amc" / name; }

std::span<const char> span_of(const std::string& s) { return {s.data(), s.size()}; }

double max_abs(const Eigen::Vector3d& v) { return v.cwiseAbs().maxCoeff(); }

struct loaded {
    asf_skeleton skeleton;
    motion amc;
};

loaded load_trial(const fs::path& dir, const std::string& subject, const std::string& trial) {
    loaded l;
    const auto ra = read_asf_file((dir / "asf-amc" / subject / (subject + ".asf")).string(), l.skeleton);
    REQUIRE_MESSAGE(ra.ok(), ra.description());
    const auto rm = read_amc_file((dir / "asf-amc" / subject / (trial + ".amc")).string(), l.skeleton, l.amc);
    REQUIRE_MESSAGE(rm.ok(), rm.description());
    return l;
}

Eigen::Matrix3d rot(int axis, double deg) {
    return Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

} // namespace

// --------------------------------------------------------------------------------------------
// (a) every shared pair

TEST_CASE("asf/amc: every shared ASF/AMC pair parses") {
    const fs::path dir = mocap_dir();
    if (dir.empty()) {
        MESSAGE(std::string(silo::test::no_shared_message()));
        return;
    }
    // Frame counts from the shared data's README (independent of this reader).
    const std::map<std::string, std::size_t> expected_frames = {
        {"01_01", 2751}, {"02_01", 343},  {"05_01", 598},  {"05_02", 1123}, {"05_03", 434},  {"05_20", 1095},
        {"09_06", 141},  {"11_01", 597},  {"16_15", 471},  {"60_10", 1197}, {"131_04", 1086}, {"135_06", 3261},
    };
    std::size_t pairs = 0;
    std::vector<fs::path> subjects;
    for (const auto& e : fs::directory_iterator(dir / "asf-amc"))
        if (e.is_directory()) subjects.push_back(e.path());
    std::sort(subjects.begin(), subjects.end());
    for (const fs::path& sub : subjects) {
        const std::string subject = sub.filename().string();
        asf_skeleton s;
        const auto ra = read_asf_file((sub / (subject + ".asf")).string(), s);
        REQUIRE_MESSAGE(ra.ok(), ra.description());
        CHECK(s.bones.size() == 30);
        CHECK(s.meters_per_unit() == doctest::Approx(0.0254 / 0.45));
        std::vector<fs::path> amcs;
        for (const auto& e : fs::directory_iterator(sub))
            if (e.path().extension() == ".amc") amcs.push_back(e.path());
        std::sort(amcs.begin(), amcs.end());
        for (const fs::path& amc : amcs) {
            CAPTURE(amc.string());
            motion m;
            const auto rm = read_amc_file(amc.string(), s, m);
            REQUIRE_MESSAGE(rm.ok(), rm.description());
            ++pairs;
            CHECK(m.format == motion_format::asf_amc);
            CHECK(m.joints.size() == 31 + 7); // root + 30 bones + 7 leaf tips
            CHECK(m.channel_count == 6 + 56); // root 6; 29 bones with 62 - 6 dof values
            CHECK(m.frame_time == doctest::Approx(1.0 / 120.0));
            CHECK(m.meters_per_unit == doctest::Approx(0.056444).epsilon(1e-4));
            const auto it = expected_frames.find(amc.stem().string());
            REQUIRE(it != expected_frames.end());
            CHECK(m.frame_count == it->second);
            CHECK(std::all_of(m.values.begin(), m.values.end(), [](double v) { return std::isfinite(v); }));
            for (std::size_t j = 0; j < m.joints.size(); ++j) CHECK(m.joints[j].parent < static_cast<int>(j));
        }
    }
    MESSAGE(pairs << " ASF/AMC pairs read");
    CHECK(pairs == expected_frames.size());
}

// --------------------------------------------------------------------------------------------
// (b) against the BVH twins

namespace {

// AMC joint -> cgspeed-mb joint at the same bone start.
const std::vector<std::pair<std::string, std::string>>& cgspeed_map() {
    static const std::vector<std::pair<std::string, std::string>> m = {
        {"root", "Hips"},           {"lhipjoint", "LHipJoint"},     {"lfemur", "LeftUpLeg"},
        {"ltibia", "LeftLeg"},      {"lfoot", "LeftFoot"},          {"ltoes", "LeftToeBase"},
        {"EndSite_ltoes", "EndSite_LeftToeBase"},                   {"rhipjoint", "RHipJoint"},
        {"rfemur", "RightUpLeg"},   {"rtibia", "RightLeg"},         {"rfoot", "RightFoot"},
        {"rtoes", "RightToeBase"},  {"EndSite_rtoes", "EndSite_RightToeBase"},
        {"lowerback", "LowerBack"}, {"upperback", "Spine"},         {"thorax", "Spine1"},
        {"lowerneck", "Neck"},      {"upperneck", "Neck1"},         {"head", "Head"},
        {"EndSite_head", "EndSite_Head"},                           {"lclavicle", "LeftShoulder"},
        {"lhumerus", "LeftArm"},    {"lradius", "LeftForeArm"},     {"lwrist", "LeftHand"},
        {"lhand", "LeftFingerBase"}, {"lfingers", "LeftHandIndex1"}, {"EndSite_lfingers", "EndSite_LeftHandIndex1"},
        {"lthumb", "LThumb"},       {"EndSite_lthumb", "EndSite_LThumb"}, {"rclavicle", "RightShoulder"},
        {"rhumerus", "RightArm"},   {"rradius", "RightForeArm"},    {"rwrist", "RightHand"},
        {"rhand", "RightFingerBase"}, {"rfingers", "RightHandIndex1"}, {"EndSite_rfingers", "EndSite_RightHandIndex1"},
        {"rthumb", "RThumb"},       {"EndSite_rthumb", "EndSite_RThumb"},
    };
    return m;
}

// Bones whose length cgspeed-mb leaves out: their children start where they start.
bool dropped_by_cgspeed(const std::string& bone) { return bone == "thorax" || bone == "lwrist" || bone == "rwrist"; }

} // namespace

TEST_CASE("asf/amc: positions match the cgspeed-mb BVH twins (02_01, 01_01, 05_20)") {
    const fs::path dir = mocap_dir();
    if (dir.empty()) {
        MESSAGE(std::string(silo::test::no_shared_message()));
        return;
    }
    for (const auto& subject_trial : {std::pair<std::string, std::string>{"02", "02_01"}, {"01", "01_01"}, {"05", "05_20"}}) {
        // (plain names, not a structured binding: older clang cannot capture those in doctest's lambdas)
        const std::string& subject = subject_trial.first;
        const std::string& trial = subject_trial.second;
        CAPTURE(trial);
        const loaded l = load_trial(dir, subject, trial);
        const motion& a = l.amc;
        motion b;
        const auto rb = read_bvh_file((dir / "bvh" / "cgspeed-mb" / (trial + ".bvh")).string(), b);
        REQUIRE_MESSAGE(rb.ok(), rb.description());
        REQUIRE(b.frame_count == a.frame_count + 1);

        struct pair_index {
            std::size_t a, b;
            int a_parent = -1, b_parent = -1; // mapped parents, for bone vectors
            bool same_point = false;          // the two joints are the same point
            bool dropped = false;             // the parent bone's length is missing from the BVH
            double dropped_length = 0;
        };
        std::vector<pair_index> pairs;
        std::map<std::string, std::size_t> b_of_a;
        for (const auto& names : cgspeed_map()) {
            const std::string& an = names.first;
            const std::string& bn = names.second;
            const int ia = a.find_joint(an), ib = b.find_joint(bn);
            REQUIRE_MESSAGE(ia >= 0, an);
            REQUIRE_MESSAGE(ib >= 0, bn);
            b_of_a[an] = static_cast<std::size_t>(ib);
        }
        for (const auto& [an, bn] : cgspeed_map()) {
            pair_index p;
            p.a = static_cast<std::size_t>(a.find_joint(an));
            p.b = b_of_a[an];
            // Same point unless a dropped bone lies between the root and this joint.
            p.same_point = true;
            for (int j = a.joints[p.a].parent; j >= 0; j = a.joints[static_cast<std::size_t>(j)].parent)
                if (dropped_by_cgspeed(a.joints[static_cast<std::size_t>(j)].name) &&
                    static_cast<std::size_t>(j) != p.a)
                    p.same_point = false;
            if (a.joints[p.a].parent >= 0) {
                const auto& parent = a.joints[static_cast<std::size_t>(a.joints[p.a].parent)];
                p.a_parent = a.joints[p.a].parent;
                p.b_parent = static_cast<int>(b_of_a.at(parent.name));
                p.dropped = dropped_by_cgspeed(parent.name);
                if (p.dropped) {
                    const int bone = l.skeleton.find_bone(parent.name);
                    REQUIRE(bone >= 0);
                    p.dropped_length = l.skeleton.bones[static_cast<std::size_t>(bone)].length;
                }
            }
            pairs.push_back(p);
        }

        double worst_point = 0, worst_vector = 0, worst_dropped = 0;
        std::size_t points = 0, vectors = 0, dropped = 0;
        for (const auto& p : pairs) {
            points += p.same_point;
            vectors += p.a_parent >= 0 && !p.dropped;
            dropped += p.dropped;
        }
        std::vector<Eigen::Vector3d> pa(a.joints.size()), pb(b.joints.size());
        std::vector<Eigen::Isometry3d> wa(a.joints.size()), wb(b.joints.size());
        for (std::size_t f = 0; f < a.frame_count; ++f) {
            joint_positions(a, f, pa, wa);
            joint_positions(b, f + 1, pb, wb);
            for (const auto& p : pairs) {
                if (p.same_point) worst_point = std::max(worst_point, max_abs(pa[p.a] - pb[p.b]));
                if (p.a_parent < 0) continue;
                const Eigen::Vector3d va = pa[p.a] - pa[static_cast<std::size_t>(p.a_parent)];
                const Eigen::Vector3d vb = pb[p.b] - pb[static_cast<std::size_t>(p.b_parent)];
                if (p.dropped)
                    worst_dropped = std::max(worst_dropped, std::abs((va - vb).norm() - p.dropped_length));
                else
                    worst_vector = std::max(worst_vector, max_abs(va - vb));
            }
        }
        MESSAGE(trial << " vs cgspeed-mb, " << a.frame_count << " frames: max |AMC - BVH| = " << worst_point
                      << " units over " << points << " coinciding joints; bone vectors: " << worst_vector << " over "
                      << vectors << "; the " << dropped
                      << " vectors across thorax/wrists differ by the dropped bone length to within " << worst_dropped);
        CHECK(points == 16);
        CHECK(vectors == 37 - 7);
        CHECK(dropped == 7);
        CHECK(worst_point < 1e-3);
        CHECK(worst_vector < 1e-3);
        CHECK(worst_dropped < 1e-3);
    }
}

TEST_CASE("asf/amc: positions match the mb75-asfnames BVH twin (16_15, centimetres)") {
    const fs::path dir = mocap_dir();
    if (dir.empty()) {
        MESSAGE(std::string(silo::test::no_shared_message()));
        return;
    }
    const loaded l = load_trial(dir, "16", "16_15");
    const motion& a = l.amc;
    motion b;
    const auto rb = read_bvh_file((dir / "bvh" / "mb75-asfnames" / "16_15.bvh").string(), b);
    REQUIRE_MESSAGE(rb.ok(), rb.description());
    REQUIRE(b.frame_count == a.frame_count);
    // MotionBuilder's OFFSET duplicates frame 0's root position; the BVH reader must drop it.
    CHECK(b.root_rule == root_offset_rule::ignore);
    const double cm_per_unit = 2.54 / 0.45;
    CHECK(a.meters_per_unit * 100 == doctest::Approx(cm_per_unit));

    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    for (std::size_t j = 0; j < a.joints.size(); ++j)
        if (const int ib = b.find_joint(a.joints[j].name); ib >= 0) pairs.emplace_back(j, static_cast<std::size_t>(ib));
    CHECK(pairs.size() == 36); // all but lhipjoint/rhipjoint, which MotionBuilder folded into the root

    double worst_keyed = 0, worst_between = 0, worst_root_translation = 0;
    std::vector<Eigen::Vector3d> pa(a.joints.size()), pb(b.joints.size());
    std::vector<Eigen::Isometry3d> wa(a.joints.size()), wb(b.joints.size());
    for (std::size_t f = 0; f < a.frame_count; ++f) {
        joint_positions(a, f, pa, wa);
        joint_positions(b, f, pb, wb);
        double worst = 0;
        for (const auto& [ia, ib] : pairs) worst = std::max(worst, max_abs(pa[ia] * cm_per_unit - pb[ib]));
        (f % 4 == 0 ? worst_keyed : worst_between) = std::max(f % 4 == 0 ? worst_keyed : worst_between, worst);
        if (f % 4 != 2) // one in-between frame (26) is off by 2e-3; the rest agree to the 6 digits written
            worst_root_translation = std::max(worst_root_translation, max_abs(pa[0] * cm_per_unit - pb[0]));
    }
    MESSAGE("16_15 vs mb75-asfnames, " << pairs.size() << " joints: max |AMC - BVH| = " << worst_keyed
                                       << " cm on the keyed frames 0, 4, 8, ... (" << (a.frame_count + 3) / 4
                                       << " frames); " << worst_between
                                       << " cm on the frames MotionBuilder interpolated; root translation "
                                       << worst_root_translation << " cm");
    // The floor is the BVH's 6 significant digits: a root z of ~150 cm is written to 1e-3 cm (error <= 5e-4).
    CHECK(worst_keyed < 1e-3);
    CHECK(worst_root_translation < 1e-3);
}

// --------------------------------------------------------------------------------------------
// bundled behaviour

TEST_CASE("asf/amc: bundled skeleton: units, limits, axis, joints and channel layout") {
    asf_skeleton s;
    const auto ra = read_asf_file(bundled("tiny.asf").string(), s);
    REQUIRE_MESSAGE(ra.ok(), ra.description());
    CHECK(s.name == "tiny");
    CHECK(s.version == "1.10");
    CHECK(s.length == 0.45);
    CHECK(s.meters_per_unit() == doctest::Approx(0.0564444).epsilon(1e-6));
    REQUIRE(s.bones.size() == 3);
    const asf_bone& hip = s.bones[0];
    CHECK(hip.name == "hip");
    CHECK(hip.id == 1);
    CHECK(hip.length == 2);
    CHECK(hip.dofs == std::vector<asf_dof>{asf_dof::rx, asf_dof::ry, asf_dof::rz});
    REQUIRE(hip.limits.size() == 3);
    CHECK(hip.limits[0].min == -160.0);
    CHECK(hip.limits[2].max == 70.0);
    CHECK(s.bones[1].parent == 0);
    CHECK(s.root.children == std::vector<int>{0, 2});
    // knee: axis -90 0 20 XYZ = Rz(20) * Rx(-90)
    CHECK((s.bones[1].axis - rot(2, 20) * rot(0, -90)).cwiseAbs().maxCoeff() < 1e-12);

    motion m;
    const auto rm = read_amc_file(bundled("tiny.amc").string(), s, m);
    REQUIRE_MESSAGE(rm.ok(), rm.description());
    CHECK(m.units.find("0.0564444 m") != std::string::npos);
    CHECK(m.root_rule == root_offset_rule::add);
    const std::vector<std::string> names = {"root", "hip", "knee", "EndSite_knee", "spine", "EndSite_spine"};
    REQUIRE(m.joints.size() == names.size());
    for (std::size_t j = 0; j < names.size(); ++j) CHECK(m.joints[j].name == names[j]);
    CHECK(m.joints[3].end_site);
    CHECK(m.joints[3].offset.isApprox(Eigen::Vector3d(0, -3, 0)));
    CHECK(m.joints[2].offset.isApprox(Eigen::Vector3d(0, -2, 0))); // at the end of hip
    CHECK(m.joints[1].offset.isZero());                             // root position 0 0 0
    using ct = channel_type;
    CHECK(m.joints[0].channels == std::vector<ct>{ct::x_position, ct::y_position, ct::z_position, ct::z_rotation,
                                                  ct::y_rotation, ct::x_rotation});
    CHECK(m.joints[1].channels == std::vector<ct>{ct::z_rotation, ct::y_rotation, ct::x_rotation});
    CHECK(m.joints[4].channels == std::vector<ct>{ct::z_rotation, ct::y_rotation});
    // Limits follow their channels: hip rz (-60 70) is channel 0.
    REQUIRE(m.joints[1].limits.size() == 3);
    CHECK(m.joints[1].limits[0].min == -60.0);
    CHECK(m.joints[1].limits[2].min == -160.0);
    CHECK(m.joints[4].limits.empty());
    REQUIRE(m.frame_count == 2);
    REQUIRE(m.channel_count == 12);
    // Frame 1: root 1 17 -3 5 -10 2 -> 1 17 -3 2 -10 5; hip 10 20 30 -> 30 20 10.
    const std::vector<double> f0 = {1, 17, -3, 2, -10, 5, 30, 20, 10, 45, -5, 5};
    for (std::size_t c = 0; c < f0.size(); ++c) CHECK(m.frame(0)[c] == f0[c]);
    CHECK(m.frame(1)[10] == -6);
    CHECK(m.frame(1)[11] == doctest::Approx(6.33626e-15)); // 3-digit exponent
    // World rotation of hip = R_root * C * Rz Ry Rx * C^T.
    std::vector<Eigen::Isometry3d> w(m.joints.size());
    forward_kinematics(m, 0, w);
    const Eigen::Matrix3d r_root = rot(2, 2) * rot(1, -10) * rot(0, 5);
    const Eigen::Matrix3d c = rot(2, 20);
    const Eigen::Matrix3d r_hip = r_root * c * rot(2, 30) * rot(1, 20) * rot(0, 10) * c.transpose();
    CHECK((w[1].linear() - r_hip).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((w[2].translation() - (Eigen::Vector3d(1, 17, -3) + r_hip * Eigen::Vector3d(0, -2, 0))).norm() < 1e-12);
}

TEST_CASE("asf/amc: angle rad in the ASF and :RADIANS in the AMC are stored in degrees") {
    const std::string asf = ":units\n  angle rad\n:root\n  order RX RY RZ\n:bonedata\n  begin\n    name a\n"
                            "    direction 1 0 0\n    length 1\n    axis 0 0 0.5235987755982988 XYZ\n    dof rz\n"
                            "    limits (-1.5707963267948966 inf)\n  end\n:hierarchy\n  begin\n    root a\n  end\n";
    asf_skeleton s;
    const auto ra = read_asf(span_of(asf), s);
    REQUIRE_MESSAGE(ra.ok(), ra.description());
    CHECK_FALSE(s.angles_in_degrees);
    CHECK(s.bones[0].axis_angles[2] == doctest::Approx(30));
    CHECK(s.bones[0].limits[0].min == doctest::Approx(-90));
    CHECK(std::isinf(s.bones[0].limits[0].max));
    motion m;
    // Without :DEGREES/:RADIANS the ASF unit (rad) applies.
    const std::string amc_default = "1\nroot 0.5 0 0\na 1\n";
    REQUIRE(read_amc(span_of(amc_default), s, m).ok());
    CHECK(m.frame(0)[2] == doctest::Approx(0.5 * 180 / std::numbers::pi)); // root channels are rz ry rx
    CHECK(m.frame(0)[3] == doctest::Approx(180 / std::numbers::pi));
    const std::string amc_deg = ":DEGREES\n1\nroot 0.5 0 0\na 1\n";
    REQUIRE(read_amc(span_of(amc_deg), s, m).ok());
    CHECK(m.frame(0)[2] == 0.5);
    const std::string amc_rad = ":RADIANS\n1\nroot 3.141592653589793 0 0\na 0\n";
    REQUIRE(read_amc(span_of(amc_rad), s, m).ok());
    CHECK(m.frame(0)[2] == doctest::Approx(180));
}

TEST_CASE("asf/amc: CRLF, tabs, comments inside headers, inline units, paren spacing") {
    const std::string asf =
        "# AST/ASF file\r\n# Copyright line inserted by a third party\r\n:version 1.10\r\n:units mass 1.0 length 0.45\r\n"
        "  # a comment inside :units\r\n\tangle\tdeg\r\n:documentation\r\n  free text, (with parens)\r\n"
        ":root\r\n\torder TX TY TZ RX RY RZ\r\n\taxis XYZ\r\n\tposition 0 0 0\r\n\torientation 0 0 0\r\n"
        ":bonedata\r\n  begin\r\n\tid 1\r\n\tname a\r\n\tdirection 0.34202 -0.939693 7.62852e-016\r\n"
        "\tlength 2\r\n\taxis 0 0 20\tXYZ\r\n\tdof rx ry\r\n\tlimits ( -160.0 , 20.0 ) (-70.0 70.0)\r\n  end\r\n"
        ":hierarchy\r\n  begin\r\n    root a\r\n  end\r\n";
    asf_skeleton s;
    const auto ra = read_asf(span_of(asf), s);
    REQUIRE_MESSAGE(ra.ok(), ra.description());
    CHECK(s.length == 0.45);
    REQUIRE(s.bones.size() == 1);
    CHECK(s.bones[0].direction[2] == doctest::Approx(7.62852e-16));
    CHECK(s.bones[0].limits[1].max == 70.0);
    const std::string amc = "#!OML:ASF H:\\x.ASF\r\n# Copyright (c) inserted\r\n:FULLY-SPECIFIED\r\n:DEGREES\r\n"
                            "1\r\nroot\t1 2 3 4 5 6\r\n# a comment between bones\r\na -1.6201e-014 2\r\n\r\n";
    motion m;
    const auto rm = read_amc(span_of(amc), s, m);
    REQUIRE_MESSAGE(rm.ok(), rm.description());
    CHECK(m.frame_count == 1);
    CHECK(m.frame(0)[6] == 2);
    CHECK(m.frame(0)[7] == doctest::Approx(-1.6201e-14));
}

TEST_CASE("asf/amc: without :FULLY-SPECIFIED an omitted bone keeps its rest pose (zeros)") {
    asf_skeleton s;
    REQUIRE(read_asf_file(bundled("tiny.asf").string(), s).ok());
    const std::string amc = ":DEGREES\n1\nroot 1 2 3 4 5 6\nknee 7\n2\nhip 1 2 3\n";
    motion m;
    const auto r = read_amc(span_of(amc), s, m);
    REQUIRE_MESSAGE(r.ok(), r.description());
    REQUIRE(m.frame_count == 2);
    CHECK(m.frame(0)[9] == 7);
    CHECK(m.frame(0)[6] == 0); // hip omitted in frame 1
    CHECK(m.frame(1)[0] == 0); // root omitted in frame 2
    CHECK(m.frame(1)[8] == 1);
}

TEST_CASE("asf/amc: translation dofs (bone axis frame) and the l dof (stretch along the parent)") {
    // Bone a: axis rotated 90 deg about z, dof tx rz l; child b; a leaf c under b.
    const std::string asf = ":root\n  order TX TY TZ\n:bonedata\n  begin\n    name a\n    direction 1 0 0\n    length 2\n"
                            "    axis 0 0 90 XYZ\n    dof tx rz l\n  end\n  begin\n    name b\n    direction 0 1 0\n"
                            "    length 1\n    dof l\n  end\n:hierarchy\n  begin\n    root a\n    a b\n  end\n";
    asf_skeleton s;
    const auto ra = read_asf(span_of(asf), s);
    REQUIRE_MESSAGE(ra.ok(), ra.description());
    const std::string amc = ":FULLY-SPECIFIED\n1\nroot 10 0 0\na 0.5 0 1.5\nb 0.25\n2\nroot 0 0 0\na 0 90 0\nb 0\n";
    motion m;
    const auto rm = read_amc(span_of(amc), s, m);
    REQUIRE_MESSAGE(rm.ok(), rm.description());
    // joints: root, a, b, EndSite_b; b's tip is moved by b's l, so it is not an end site.
    REQUIRE(m.joints.size() == 4);
    CHECK_FALSE(m.joints[3].end_site);
    auto p = joint_positions(m, 0);
    // a: tx 0.5 in a's axis frame = (0, 0.5, 0); its end stretches by 1.5 along (1, 0, 0).
    CHECK((p[1] - Eigen::Vector3d(10, 0.5, 0)).norm() < 1e-12);
    CHECK((p[2] - Eigen::Vector3d(10 + 3.5, 0.5, 0)).norm() < 1e-12);
    CHECK((p[3] - Eigen::Vector3d(13.5, 0.5 + 1.25, 0)).norm() < 1e-12);
    p = joint_positions(m, 1);
    // rz 90 about a's local z (= global z, since C is about z): b's offset (2, 0, 0) turns to (0, 2, 0).
    CHECK((p[2] - Eigen::Vector3d(0, 2, 0)).norm() < 1e-12);
    CHECK((p[3] - Eigen::Vector3d(-1, 2, 0)).norm() < 1e-12);
}

TEST_CASE("asf/amc: amc_options frame_time") {
    asf_skeleton s;
    REQUIRE(read_asf_file(bundled("tiny.asf").string(), s).ok());
    motion m;
    amc_options o;
    o.frame_time = 1.0 / 60.0;
    REQUIRE(read_amc_file(bundled("tiny.amc").string(), s, m, o).ok());
    CHECK(m.frame_time == 1.0 / 60.0);
    o.frame_time = 0;
    motion untouched;
    const auto r = read_amc_file(bundled("tiny.amc").string(), s, untouched, o);
    CHECK(r.status == parse_status::invalid_value);
    CHECK(untouched.joints.empty());
}

// --------------------------------------------------------------------------------------------
// (c) invalid inputs

namespace {

struct invalid_case {
    const char* file; ///< under tests/data/asf_amc/
    parse_status status;
    std::size_t line, column;
    const char* message_part;
    std::size_t max_bones = 0, max_line = 0, max_frames = 0, max_values = 0; ///< 0: default
};

const invalid_case invalid_cases[] = {
    // ASF
    {"invalid/asf_empty.asf", parse_status::unexpected_end, 1, 1, "empty file"},
    {"invalid/asf_not_a_keyword.asf", parse_status::unexpected_token, 2, 1, "expected a ':' keyword"},
    {"invalid/asf_no_root.asf", parse_status::unexpected_end, 3, 1, "without a :root section"},
    {"invalid/asf_no_hierarchy.asf", parse_status::unexpected_end, 9, 1, "without a :hierarchy section"},
    {"invalid/asf_truncated_bonedata.asf", parse_status::unexpected_end, 8, 1, "file ends inside bone 'hip', expected 'end'"},
    {"invalid/asf_unknown_dof.asf", parse_status::unknown_channel, 8, 12, "unknown dof 'rq'"},
    {"invalid/asf_bad_number.asf", parse_status::bad_number, 6, 20, "bad number 'O.5' for direction"},
    {"invalid/asf_missing_end.asf", parse_status::unexpected_token, 9, 3, "expected 'end' of bone 'hip' before 'begin'"},
    {"invalid/asf_missing_end_at_section.asf", parse_status::unexpected_token, 9, 1,
     "expected 'end' of bone 'hip' before ':hierarchy'"},
    {"invalid/asf_limits_count.asf", parse_status::count_mismatch, 11, 3, "has 3 dof(s) but 4 limit values, expected 6"},
    {"invalid/asf_duplicate_bone.asf", parse_status::duplicate_name, 10, 10, "bone name 'hip' used twice"},
    {"invalid/asf_hierarchy_unknown_bone.asf", parse_status::unknown_bone, 11, 14, "bone 'knee' in :hierarchy is not in :bonedata"},
    {"invalid/asf_detached_bone.asf", parse_status::invalid_value, 10, 10, "bone 'knee' is not connected to the root"},
    {"invalid/asf_two_parents.asf", parse_status::invalid_value, 17, 9, "bone 'knee' has a second parent 'hip'"},
    {"invalid/asf_hierarchy_no_end.asf", parse_status::unexpected_end, 18, 1, "file ends inside :hierarchy"},
    {"invalid/asf_too_many_bones.asf", parse_status::limit_exceeded, 14, 3, "more than 2 bones (limit)", 2},
    {"invalid/asf_line_too_long.asf", parse_status::limit_exceeded, 5, 90, "longer than the limit of 64 bytes", 0, 64},
    {"invalid/asf_huge_id.asf", parse_status::bad_number, 5, 8, "bad bone id"},
    {"invalid/asf_bad_angle_unit.asf", parse_status::unexpected_token, 4, 9, "bad angle unit 'grad'"},
    {"invalid/asf_zero_length_unit.asf", parse_status::invalid_value, 2, 10, "units length must be positive"},
    {"invalid/asf_bad_axis_order.asf", parse_status::unexpected_token, 8, 17, "bad rotation order 'XYY'"},
    {"invalid/asf_negative_length.asf", parse_status::invalid_value, 7, 12, "bone length must not be negative"},
    {"invalid/asf_unknown_field.asf", parse_status::unexpected_token, 8, 5, "unknown bone field 'colour'"},
    // AMC, read against tiny.asf (root 6 values, hip 3, knee 1, spine 2)
    {"invalid/amc_unknown_bone.amc", parse_status::unknown_bone, 5, 1, "bone 'lfoo' is not in the ASF"},
    {"invalid/amc_too_few_values.amc", parse_status::count_mismatch, 5, 10, "frame 1: bone 'hip' has 2 values, expected 3"},
    {"invalid/amc_too_many_values.amc", parse_status::count_mismatch, 5, 9, "frame 1: bone 'knee' has 2 values, expected 1"},
    {"invalid/amc_non_contiguous.amc", parse_status::invalid_value, 8, 1, "frame 3 follows frame 1"},
    {"invalid/amc_starts_at_zero.amc", parse_status::invalid_value, 3, 1, "numbered from 1, found frame 0"},
    {"invalid/amc_missing_bone.amc", parse_status::count_mismatch, 7, 1, "frame 1: bone 'spine' is missing"},
    {"invalid/amc_truncated.amc", parse_status::count_mismatch, 10, 1, "frame 2: bone 'hip' is missing"},
    {"invalid/amc_bad_number.amc", parse_status::bad_number, 6, 6, "frame 1: bone 'knee': bad number '4S'"},
    {"invalid/amc_duplicate_bone.amc", parse_status::duplicate_name, 6, 1, "frame 1: bone 'hip' is listed twice"},
    {"invalid/amc_line_too_long.amc", parse_status::limit_exceeded, 4, 45, "longer than the limit of 40 bytes", 0, 40},
    {"invalid/amc_too_many_frames.amc", parse_status::limit_exceeded, 13, 1, "more than 2 frames (limit)", 0, 0, 2},
    {"tiny.amc", parse_status::limit_exceeded, 9, 1, "2 frames x 12 channels is over the limit of 20 values", 0, 0, 0, 20},
    {"invalid/amc_huge_frame_number.amc", parse_status::bad_number, 3, 1, "bad frame number"},
    {"invalid/amc_data_before_frame.amc", parse_status::unexpected_token, 2, 1, "expected a frame number before bone data"},
    {"invalid/amc_unknown_keyword.amc", parse_status::unexpected_token, 2, 1, "unknown AMC keyword ':DEGREEZ'"},
    {"invalid/amc_no_frames.amc", parse_status::unexpected_end, 4, 1, "file ends without any frame"},
    {"invalid/amc_keyword_after_frames.amc", parse_status::unexpected_token, 8, 1, "after the first frame"},
    {"invalid/amc_junk_after_frame_number.amc", parse_status::unexpected_token, 3, 3, "unexpected '2' after frame number 1"},
    {"invalid/no_such_file.amc", parse_status::io_error, 0, 0, "cannot open file"},
};

} // namespace

TEST_CASE("asf/amc: invalid inputs give the exact status, line and column") {
    asf_skeleton tiny;
    REQUIRE(read_asf_file(bundled("tiny.asf").string(), tiny).ok());
    for (const invalid_case& c : invalid_cases) {
        CAPTURE(c.file);
        const fs::path path = bundled(c.file);
        parse_result r;
        const std::string ext = path.extension().string();
        if (ext == ".asf") {
            asf_options o;
            if (c.max_bones) o.max_bones = c.max_bones;
            if (c.max_line) o.max_line_length = c.max_line;
            asf_skeleton s;
            s.name = "untouched";
            r = read_asf_file(path.string(), s, o);
            CHECK(s.name == "untouched"); // nothing partial
            CHECK(s.bones.empty());
        } else {
            amc_options o;
            if (c.max_line) o.max_line_length = c.max_line;
            if (c.max_frames) o.max_frames = c.max_frames;
            if (c.max_values) o.max_values = c.max_values;
            motion m;
            m.source = "untouched";
            r = read_amc_file(path.string(), tiny, m, o);
            CHECK(m.source == "untouched");
            CHECK(m.values.empty());
        }
        CHECK_MESSAGE(r.status == c.status, to_string(r.status), " ", r.description());
        CHECK_MESSAGE(r.line == c.line, r.description());
        CHECK_MESSAGE(r.column == c.column, r.description());
        CHECK_MESSAGE(r.message.find(c.message_part) != std::string::npos, r.description());
        // "file:line:col: message"
        if (c.line > 0)
            CHECK(r.description().find(path.filename().string() + ":" + std::to_string(c.line) + ":" +
                                       std::to_string(c.column) + ": ") != std::string::npos);
    }
}

TEST_CASE("asf/amc: truncating a valid file anywhere never crashes and never returns partial data") {
    const std::string asf = silo::test::read_text(bundled("tiny.asf"));
    const std::string amc = silo::test::read_text(bundled("tiny.amc"));
    asf_skeleton full;
    REQUIRE(read_asf(span_of(asf), full).ok());
    std::size_t asf_ok = 0, amc_ok = 0;
    for (std::size_t n = 0; n < asf.size(); ++n) {
        asf_skeleton s;
        const auto r = read_asf(std::span<const char>(asf.data(), n), s);
        if (r.ok()) ++asf_ok;
        else CHECK(s.bones.empty());
    }
    for (std::size_t n = 0; n < amc.size(); ++n) {
        motion m;
        const auto r = read_amc(std::span<const char>(amc.data(), n), full, m);
        if (r.ok()) {
            ++amc_ok;
            CHECK(m.frame_count >= 1);
        } else {
            CHECK(m.values.empty());
            CHECK(r.line >= 1);
        }
    }
    // ASF: only the cut of the final newline parses.  AMC stores no frame count, so a cut at a frame
    // boundary cannot be detected: "... spine 5 -5" with and without its newline (1 frame), and the
    // whole file without its final newline (2 frames).
    MESSAGE("prefixes that still parse: ASF " << asf_ok << ", AMC " << amc_ok);
    CHECK(asf_ok == 1);
    CHECK(amc_ok == 3);
}

// --------------------------------------------------------------------------------------------
// (d) through write_bvh and back

namespace {

double round_trip_error(const motion& a) {
    const std::string text = write_bvh(a);
    motion b;
    const auto r = read_bvh(span_of(text), b);
    REQUIRE_MESSAGE(r.ok(), r.description());
    REQUIRE(b.joints.size() == a.joints.size());
    REQUIRE(b.frame_count == a.frame_count);
    for (std::size_t j = 0; j < a.joints.size(); ++j) {
        CHECK(b.joints[j].name == a.joints[j].name);
        CHECK(b.joints[j].parent == a.joints[j].parent);
        CHECK(b.joints[j].axis.isIdentity());
    }
    double worst = 0;
    std::vector<Eigen::Vector3d> pa(a.joints.size()), pb(b.joints.size());
    std::vector<Eigen::Isometry3d> wa(a.joints.size()), wb(b.joints.size());
    for (std::size_t f = 0; f < a.frame_count; ++f) {
        joint_positions(a, f, pa, wa);
        joint_positions(b, f, pb, wb);
        for (std::size_t j = 0; j < a.joints.size(); ++j) worst = std::max(worst, max_abs(pa[j] - pb[j]));
    }
    return worst;
}

} // namespace

TEST_CASE("asf/amc: write_bvh folds the axis and read_bvh gives the same world positions") {
    {
        asf_skeleton s;
        motion m;
        REQUIRE(read_asf_file(bundled("tiny.asf").string(), s).ok());
        REQUIRE(read_amc_file(bundled("tiny.amc").string(), s, m).ok());
        const double e = round_trip_error(m);
        MESSAGE("tiny: max |FK(AMC) - FK(BVH)| = " << e);
        CHECK(e < 1e-6);
    }
    const fs::path dir = mocap_dir();
    if (dir.empty()) {
        MESSAGE(std::string(silo::test::no_shared_message()));
        return;
    }
    for (const auto& subject_trial : {std::pair<std::string, std::string>{"02", "02_01"}, {"05", "05_20"}, {"135", "135_06"}}) {
        const std::string& subject = subject_trial.first;
        const std::string& trial = subject_trial.second;
        const loaded l = load_trial(dir, subject, trial);
        const double e = round_trip_error(l.amc);
        MESSAGE(trial << ": max |FK(AMC) - FK(write_bvh -> read_bvh)| = " << e << " units over " << l.amc.frame_count
                      << " frames");
        CHECK(e < 1e-6);
    }
}
