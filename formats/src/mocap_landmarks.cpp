// Landmarks of captured skeletons (see mocap_landmarks.hpp for the rules).
#include "silo/io/mocap_landmarks.hpp"

#include "silo/body/body_dimensions.hpp"
#include "silo/body/rotation_maps.hpp"

#include <algorithm>
#include <cstdio>
#include <string_view>
#include <vector>

namespace silo::io {
namespace {

using names = std::span<const std::string_view>;
using silo::point_of_interest;

// Candidate names per landmark, in order of preference.  Families:
//   mb   = cgspeed MotionBuilder (2010, 2008, re-saved), max = cgspeed 3dsMax,
//   daz  = cgspeed Daz/Poser, asf = CMU ASF bone names (AMC and MotionBuilder 7.5
//   BVH; a joint is the START of its bone), cc = iClone Character Creator.
constexpr std::string_view pelvis_names[] = {"Hips", "hip", "CC_Base_Hip", "CC_Base_Pelvis", "root", "pelvis", "Pelvis"};
// WHY "lowerneck" before "Neck": in cgspeed-max "Neck" is mid-neck and "lowerneck" the base.
constexpr std::string_view neck_names[] = {"lowerneck", "Neck", "neck", "CC_Base_NeckTwist01"};
constexpr std::string_view chest_names[] = {"Spine", "Chest", "chest", "thorax", "CC_Base_Spine02"};
constexpr std::string_view skull_names[] = {"Head", "head", "CC_Base_Head"};
constexpr std::string_view l_shoulder_names[] = {"LeftArm", "lShldr", "lhumerus", "CC_Base_L_Upperarm", "LeftShoulder"};
constexpr std::string_view r_shoulder_names[] = {"RightArm", "rShldr", "rhumerus", "CC_Base_R_Upperarm", "RightShoulder"};
constexpr std::string_view l_elbow_names[] = {"LeftForeArm", "LeftElbow", "lForeArm", "lradius", "CC_Base_L_Forearm"};
constexpr std::string_view r_elbow_names[] = {"RightForeArm", "RightElbow", "rForeArm", "rradius", "CC_Base_R_Forearm"};
constexpr std::string_view l_wrist_names[] = {"LeftHand", "LeftWrist", "lHand", "lwrist", "CC_Base_L_Hand"};
constexpr std::string_view r_wrist_names[] = {"RightHand", "RightWrist", "rHand", "rwrist", "CC_Base_R_Hand"};
// The hand point should move with wrist flexion: in CMU skeletons the `lhand`
// bone starts at the end of `lwrist`, which only twists, so `lfingers` (the start
// of the finger bone) is taken there; cgspeed skeletons drop the lwrist length, so
// the index finger's end site is the nearest to the knuckles.
constexpr std::string_view l_hand_names[] = {"CC_Base_L_Mid1",   "lMid1",     "lfingers",          "EndSite_LeftHandIndex1",
                                             "EndSite_LFingers", "LeftHandIndex1", "LFingers",     "lhand"};
constexpr std::string_view r_hand_names[] = {"CC_Base_R_Mid1",   "rMid1",      "rfingers",          "EndSite_RightHandIndex1",
                                             "EndSite_RFingers", "RightHandIndex1", "RFingers",     "rhand"};
constexpr std::string_view l_thumb_names[] = {"CC_Base_L_Thumb1", "lThumb1", "EndSite_LThumb", "EndSite_lthumb"};
constexpr std::string_view r_thumb_names[] = {"CC_Base_R_Thumb1", "rThumb1", "EndSite_RThumb", "EndSite_rthumb"};
constexpr std::string_view l_hip_names[] = {"LeftUpLeg", "LeftHip", "lThigh", "lfemur", "CC_Base_L_Thigh"};
constexpr std::string_view r_hip_names[] = {"RightUpLeg", "RightHip", "rThigh", "rfemur", "CC_Base_R_Thigh"};
constexpr std::string_view l_knee_names[] = {"LeftLeg", "LeftKnee", "lShin", "ltibia", "CC_Base_L_Calf"};
constexpr std::string_view r_knee_names[] = {"RightLeg", "RightKnee", "rShin", "rtibia", "CC_Base_R_Calf"};
constexpr std::string_view l_ankle_names[] = {"LeftFoot", "LeftAnkle", "lFoot", "lfoot", "CC_Base_L_Foot"};
constexpr std::string_view r_ankle_names[] = {"RightFoot", "RightAnkle", "rFoot", "rfoot", "CC_Base_R_Foot"};
constexpr std::string_view l_toe_names[] = {"LeftToeBase", "LeftToe", "ltoes", "CC_Base_L_ToeBase"};
constexpr std::string_view r_toe_names[] = {"RightToeBase", "RightToe", "rtoes", "CC_Base_R_ToeBase"};

constexpr std::array<names, 2> shoulder_names = {names(l_shoulder_names), names(r_shoulder_names)};
constexpr std::array<names, 2> elbow_names = {names(l_elbow_names), names(r_elbow_names)};
constexpr std::array<names, 2> wrist_names = {names(l_wrist_names), names(r_wrist_names)};
constexpr std::array<names, 2> hand_names = {names(l_hand_names), names(r_hand_names)};
constexpr std::array<names, 2> thumb_names = {names(l_thumb_names), names(r_thumb_names)};
constexpr std::array<names, 2> hip_names = {names(l_hip_names), names(r_hip_names)};
constexpr std::array<names, 2> knee_names = {names(l_knee_names), names(r_knee_names)};
constexpr std::array<names, 2> ankle_names = {names(l_ankle_names), names(r_ankle_names)};
constexpr std::array<names, 2> toe_names = {names(l_toe_names), names(r_toe_names)};
constexpr std::array<std::array<std::string_view, 2>, 2> eye_names = {{{"leftEye", "rightEye"},
                                                                       {"CC_Base_L_Eye", "CC_Base_R_Eye"}}};

std::string join(names list) {
    std::string s;
    for (std::string_view n : list) {
        if (!s.empty()) s += ", ";
        s += n;
    }
    return s;
}

struct skeleton_view {
    const motion& m;
    std::vector<Eigen::Isometry3d> rest; // world transforms with every channel zero

    bool is_ancestor(int a, int b) const noexcept { // a is a strict ancestor of b
        for (int p = m.joints[static_cast<std::size_t>(b)].parent; p >= 0; p = m.joints[static_cast<std::size_t>(p)].parent)
            if (p == a) return true;
        return false;
    }
    Eigen::Vector3d rest_pos(int j) const { return rest[static_cast<std::size_t>(j)].translation(); }
    double rest_dist(int a, int b) const { return (rest_pos(a) - rest_pos(b)).norm(); }

    template <class Check>
    int find(names list, Check&& ok) const {
        for (std::string_view n : list) {
            const int j = m.find_joint(n);
            if (j >= 0 && ok(j)) return j;
        }
        return -1;
    }
    int end_site_of(int j) const {
        for (std::size_t i = 0; i < m.joints.size(); ++i)
            if (m.joints[i].parent == j && m.joints[i].end_site) return static_cast<int>(i);
        return -1;
    }
};

landmark_source at_joint(const motion& m, int j) {
    landmark_source s;
    s.joint = j;
    s.description = m.joints[static_cast<std::size_t>(j)].name;
    return s;
}

/// A point rigid on joint j, given by its rest-pose world position.
landmark_source rigid_on(const skeleton_view& v, int j, const Eigen::Vector3d& rest_world, std::string description) {
    landmark_source s;
    s.joint = j;
    s.local = v.rest[static_cast<std::size_t>(j)].inverse() * rest_world;
    s.description = std::move(description);
    return s;
}

Eigen::Vector3d unit_or(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
    const double n = v.norm();
    return n > 1e-12 ? Eigen::Vector3d(v / n) : fallback;
}

std::string format_length(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

} // namespace

bool map_landmarks(const motion& m, mocap_landmark_map& out, std::string& error) {
    out = mocap_landmark_map{};
    const std::string where = m.source.empty() ? std::string("motion") : m.source;
    if (m.joints.empty() || m.frame_count == 0) {
        error = where + ": no joints or no frames";
        return false;
    }
    // Rest pose: every channel zero (a copy of the skeleton with one zero frame).
    motion rest_motion;
    rest_motion.joints = m.joints;
    rest_motion.channel_count = m.channel_count;
    rest_motion.frame_count = 1;
    rest_motion.values.assign(m.channel_count, 0.0);
    rest_motion.root_rule = m.root_rule;
    skeleton_view v{m, std::vector<Eigen::Isometry3d>(m.joints.size())};
    forward_kinematics(rest_motion, 0, v.rest);

    auto fail = [&](std::string_view landmark, names tried, std::string_view why = {}) {
        error = where + ": no joint for landmark '" + std::string(landmark) + "' (tried " + join(tried) + ")";
        if (!why.empty()) error += "; " + std::string(why);
        return false;
    };
    using pi = point_of_interest;
    auto set = [&out, &m](pi p, int j) { out.points[index(p)] = at_joint(m, j); };
    auto any = [](int) { return true; };

    // Legs and arms first (their chains anchor the checks of the midline).
    std::array<int, 2> hip{}, knee{}, ankle{}, toe{}, shoulder{}, elbow{}, wrist{}, hand{};
    for (std::size_t s = 0; s < 2; ++s) {
        const std::string_view side = s == 0 ? "l_" : "r_";
        hip[s] = v.find(hip_names[s], any);
        if (hip[s] < 0) return fail(std::string(side) + "hip", hip_names[s]);
        knee[s] = v.find(knee_names[s], [&](int j) { return v.is_ancestor(hip[s], j); });
        if (knee[s] < 0) return fail(std::string(side) + "knee", knee_names[s], "must be below the hip");
        ankle[s] = v.find(ankle_names[s], [&](int j) { return v.is_ancestor(knee[s], j); });
        if (ankle[s] < 0) return fail(std::string(side) + "ankle", ankle_names[s], "must be below the knee");
        toe[s] = v.find(toe_names[s], [&](int j) { return v.is_ancestor(ankle[s], j); });
        if (toe[s] < 0) toe[s] = v.end_site_of(ankle[s]);
        if (toe[s] < 0) return fail(std::string(side) + "toe", toe_names[s], "and the ankle has no end site");
    }
    const double leg = 0.5 * (v.rest_dist(hip[0], knee[0]) + v.rest_dist(knee[0], ankle[0]) +
                              v.rest_dist(hip[1], knee[1]) + v.rest_dist(knee[1], ankle[1]));
    const silo::body_dimensions standard = silo::standard_body_dimensions();
    out.figure_scale = leg / (0.5 * (standard.upper_leg[0] + standard.lower_leg[0] + standard.upper_leg[1] +
                                     standard.lower_leg[1]));
    const double tiny = 0.02 * leg; // "not at the same place" in rest-pose distances

    const int skull = v.find(skull_names, any);
    const int neck = v.find(neck_names, [&](int j) { return skull < 0 || v.is_ancestor(j, skull); });
    if (neck < 0) return fail("neck", neck_names, "must be above the head joint");
    for (std::size_t s = 0; s < 2; ++s) {
        const std::string_view side = s == 0 ? "l_" : "r_";
        shoulder[s] = v.find(shoulder_names[s], [&](int j) {
            return !v.is_ancestor(neck, j) && v.rest_dist(j, neck) > tiny; // not the clavicle, not above the neck
        });
        if (shoulder[s] < 0) return fail(std::string(side) + "shoulder", shoulder_names[s]);
        elbow[s] = v.find(elbow_names[s], [&](int j) { return v.is_ancestor(shoulder[s], j); });
        if (elbow[s] < 0) return fail(std::string(side) + "elbow", elbow_names[s], "must be below the shoulder");
        wrist[s] = v.find(wrist_names[s], [&](int j) { return v.is_ancestor(elbow[s], j); });
        if (wrist[s] < 0) return fail(std::string(side) + "wrist", wrist_names[s], "must be below the elbow");
        hand[s] = v.find(hand_names[s], [&](int j) { return v.is_ancestor(wrist[s], j) && v.rest_dist(j, wrist[s]) > tiny; });
        if (hand[s] < 0) return fail(std::string(side) + "hand", hand_names[s], "must be below the wrist and away from it");
    }
    const int pelvis = v.find(pelvis_names, [&](int j) {
        return v.is_ancestor(j, hip[0]) && v.is_ancestor(j, hip[1]) && v.is_ancestor(j, neck);
    });
    if (pelvis < 0) return fail("pelvis", pelvis_names, "must be above both hips and the neck");
    int chest = v.find(chest_names, [&](int j) {
        return v.is_ancestor(pelvis, j) && v.is_ancestor(j, neck) && v.rest_dist(j, pelvis) > tiny &&
               v.rest_dist(j, neck) > tiny;
    });
    std::string chest_note;
    if (chest < 0) {
        // Structural fallback: the spine joint nearest 60% of the way up from pelvis to neck.
        double best = 1e300;
        const double span = v.rest_dist(pelvis, neck);
        for (int j = m.joints[static_cast<std::size_t>(neck)].parent; j >= 0 && j != pelvis;
             j = m.joints[static_cast<std::size_t>(j)].parent) {
            const double e = std::abs(v.rest_dist(j, pelvis) - 0.6 * span);
            if (e < best) {
                best = e;
                chest = j;
            }
        }
        if (chest < 0) return fail("chest", chest_names, "and no spine joint between the pelvis and the neck");
        chest_note = " (nearest 60% up the spine)";
    }

    set(pi::pelvis, pelvis);
    set(pi::neck, neck);
    set(pi::chest, chest);
    out.points[index(pi::chest)].description += chest_note;
    for (std::size_t s = 0; s < 2; ++s) {
        out.points[index(pi::l_shoulder) + s] = at_joint(m, shoulder[s]);
        out.points[index(pi::l_elbow) + s] = at_joint(m, elbow[s]);
        out.points[index(pi::l_wrist) + s] = at_joint(m, wrist[s]);
        out.points[index(pi::l_hand) + s] = at_joint(m, hand[s]);
        out.points[index(pi::l_hip) + s] = at_joint(m, hip[s]);
        out.points[index(pi::l_knee) + s] = at_joint(m, knee[s]);
        out.points[index(pi::l_ankle) + s] = at_joint(m, ankle[s]);
        out.points[index(pi::l_toe) + s] = at_joint(m, toe[s]);
    }

    // Rest-pose directions for the derived points.
    const Eigen::Vector3d up_rest = unit_or(v.rest_pos(neck) - v.rest_pos(pelvis), Eigen::Vector3d::UnitY());
    const Eigen::Vector3d lateral_rest =
        unit_or(v.rest_pos(hip[0]) - v.rest_pos(hip[1]), Eigen::Vector3d::UnitX());
    const Eigen::Vector3d forward_rest = silo::perpendicular_unit(lateral_rest.cross(up_rest), up_rest, Eigen::Vector3d::UnitZ());

    // Head top: the head joint's end site, else a point rigid on the head joint,
    // the standard head length (scaled to this figure) up the rest spine direction.
    if (skull >= 0) {
        out.skull = at_joint(m, skull);
        out.has_skull = true;
        const int top = v.end_site_of(skull);
        // WHY the distance test: re-saved files can write every End Site OFFSET as 0.
        if (top >= 0 && v.rest_dist(top, skull) > tiny) {
            out.points[index(pi::head)] = at_joint(m, top);
        } else {
            const double len = standard.head_length * out.figure_scale;
            out.points[index(pi::head)] =
                rigid_on(v, skull, v.rest_pos(skull) + up_rest * len,
                         "rigid on " + m.joints[static_cast<std::size_t>(skull)].name + ": " + format_length(len) +
                             " up the rest spine (no usable end site)");
        }
    } else {
        // No head joint: the neck chain's end site.
        const int top = v.end_site_of(neck);
        if (top < 0) return fail("head", skull_names, "and the neck has no end site");
        out.points[index(pi::head)] = at_joint(m, top);
    }

    // Face: the eyes' mid-point, else a point 10 cm (scaled) in front of the head
    // joint in the rest pose; both rigid on the head joint.
    if (skull >= 0) {
        for (const auto& pair : eye_names) {
            const int le = m.find_joint(pair[0]), re = m.find_joint(pair[1]);
            if (le >= 0 && re >= 0 && v.is_ancestor(skull, le) && v.is_ancestor(skull, re)) {
                out.face = rigid_on(v, skull, 0.5 * (v.rest_pos(le) + v.rest_pos(re)),
                                    "rigid on " + m.joints[static_cast<std::size_t>(skull)].name + ": mid-point of " +
                                        std::string(pair[0]) + ", " + std::string(pair[1]));
                out.has_face = true;
                break;
            }
        }
        if (!out.has_face) {
            out.face = rigid_on(v, skull, v.rest_pos(skull) + forward_rest * (0.1 * out.figure_scale),
                                "rigid on " + m.joints[static_cast<std::size_t>(skull)].name +
                                    ": in front of it in the rest pose");
            out.has_face = true;
        }
    }

    // Thumb side: a thumb joint or tip, rigid on the wrist joint (so it follows the
    // forearm's twist but not the thumb's own motion), placed from the rest pose,
    // or from frame 0 where the rest pose has the thumb on the wrist -> hand line
    // (MotionBuilder 7.5 bakes the ASF bone axes into the channels, so its rest
    // pose has every arm bone along one line).  A zero End Site gives nothing.
    std::vector<Eigen::Isometry3d> first(m.joints.size());
    forward_kinematics(m, 0, first);
    for (std::size_t s = 0; s < 2; ++s) {
        for (int attempt = 0; attempt < 2 && !out.has_thumb[s]; ++attempt) {
            const std::vector<Eigen::Isometry3d>& pose = attempt == 0 ? v.rest : first;
            auto at = [&pose](int j) -> Eigen::Vector3d { return pose[static_cast<std::size_t>(j)].translation(); };
            const Eigen::Vector3d hand_dir = unit_or(at(hand[s]) - at(wrist[s]), Eigen::Vector3d::UnitX());
            const int k = v.find(thumb_names[s], [&](int j) {
                const Eigen::Vector3d t = at(j) - at(wrist[s]);
                return v.is_ancestor(wrist[s], j) && (t - hand_dir * hand_dir.dot(t)).norm() > 0.25 * tiny;
            });
            if (k < 0) continue;
            const auto w = static_cast<std::size_t>(wrist[s]);
            out.thumb[s].joint = wrist[s];
            out.thumb[s].local = pose[w].inverse() * at(k);
            out.thumb[s].description = "rigid on " + m.joints[w].name + ": " + m.joints[static_cast<std::size_t>(k)].name +
                                       (attempt == 0 ? " in the rest pose" : " in frame 0");
            out.has_thumb[s] = true;
        }
    }

    // Left really the performer's left?  Sample up to 64 frames.
    std::vector<Eigen::Isometry3d> scratch(m.joints.size());
    silo::landmark_set l;
    double sum = 0;
    std::size_t n = 0;
    const std::size_t step = std::max<std::size_t>(1, m.frame_count / 64);
    for (std::size_t f = 0; f < m.frame_count; f += step) {
        landmarks_at(m, out, f, scratch, l);
        const Eigen::Vector3d lat = (l[pi::l_hip] - l[pi::r_hip]) + (l[pi::l_shoulder] - l[pi::r_shoulder]);
        Eigen::Vector3d fwd = (l[pi::l_toe] - l[pi::l_ankle]) + (l[pi::r_toe] - l[pi::r_ankle]);
        fwd.y() = 0;
        const Eigen::Vector3d left = Eigen::Vector3d::UnitY().cross(fwd);
        if (lat.norm() > 0 && left.norm() > 0) {
            sum += lat.normalized().dot(left.normalized());
            ++n;
        }
    }
    out.left_is_left = n ? sum / static_cast<double>(n) : 0.0;
    return true;
}

void landmarks_at(const motion& m, const mocap_landmark_map& map, std::size_t f, std::span<Eigen::Isometry3d> scratch,
                  silo::landmark_set& out) {
    forward_kinematics(m, f, scratch);
    auto pos = [&](const landmark_source& s) -> Eigen::Vector3d {
        return scratch[static_cast<std::size_t>(s.joint)] * s.local;
    };
    for (std::size_t i = 0; i < silo::point_count; ++i) out.points[i] = pos(map.points[i]);
    out.has_skull = map.has_skull;
    out.has_face = map.has_face;
    out.has_thumb = map.has_thumb;
    out.skull = map.has_skull ? pos(map.skull) : Eigen::Vector3d::Zero();
    out.face = map.has_face ? pos(map.face) : Eigen::Vector3d::Zero();
    for (std::size_t s = 0; s < 2; ++s) out.thumb[s] = map.has_thumb[s] ? pos(map.thumb[s]) : Eigen::Vector3d::Zero();
}

} // namespace silo::io
