// Track export: a pose sequence retargeted from a real CMU trial (bundled
// data/mocap/bvh/cgspeed-mb/02_01.bvh, a walk) with a moving image mapping, to
// BVH (re-read with the project's BVH reader; every joint's world position =
// root + forward_kinematics to 1e-3 m), glTF (re-read with tinygltf; node world
// positions from the glTF TRS alone; Khronos validator when installed) and
// poses.csv (round trip; errors with line:column); then silo-gltf on a poses.csv.
#include "gltf_validation.hpp"
#include "support.hpp"

#include "silo/io/bvh.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion_retarget.hpp"
#include "silo/io/track_export.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/render_silhouette.hpp"

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using silo::io::track_motion;
using pp = silo::pose_parameter;

namespace {

const fs::path walk_bvh = silo::test::source_dir() / "data/mocap/bvh/cgspeed-mb/02_01.bvh";

// The walk retargeted onto the standard model (as silo-render does), with an image
// mapping that moves: tx, ty drift and the scale wobbles around 200 px/m.
track_motion retargeted_walk(std::size_t max_frames = 0) {
    silo::io::motion m;
    const silo::io::parse_result r = silo::io::read_mocap_file(walk_bvh.string(), m);
    REQUIRE_MESSAGE(r.ok(), r.description());
    silo::io::mocap_landmark_map map;
    std::string err;
    REQUIRE_MESSAGE(silo::io::map_landmarks(m, map, err), err);
    std::vector<silo::landmark_set> lms;
    silo::io::motion_landmarks(m, map, lms);
    track_motion t;
    t.dimensions = silo::standard_body_dimensions();
    silo::io::retarget_frames(t.dimensions, lms, t.poses);
    if (max_frames > 0 && t.poses.size() > max_frames) t.poses.resize(max_frames);
    for (std::size_t k = 0; k < t.poses.size(); ++k) {
        t.poses[k][silo::index(pp::image_tx)] = 320 + 2.5 * double(k);
        t.poses[k][silo::index(pp::image_ty)] = 400 - 0.5 * double(k) + 3 * std::sin(0.2 * double(k));
        t.poses[k][silo::index(pp::image_scale)] = 200 + double(k % 3); // median 201 (with >= 3 frames)
    }
    t.fps = 120;
    return t;
}

// Expected pelvis position, from the header's definition (not the library's helper).
Eigen::Vector3d expected_root(const track_motion& t, std::size_t k, double pelvis_height) {
    std::vector<double> s;
    for (const auto& q : t.poses) s.push_back(q[silo::index(pp::image_scale)]);
    std::sort(s.begin(), s.end());
    const double med = s.size() % 2 ? s[s.size() / 2] : 0.5 * (s[s.size() / 2 - 1] + s[s.size() / 2]);
    const auto& q0 = t.poses[0];
    const auto& q = t.poses[k];
    return {(q[silo::index(pp::image_tx)] - q0[silo::index(pp::image_tx)]) / med,
            pelvis_height - (q[silo::index(pp::image_ty)] - q0[silo::index(pp::image_ty)]) / med, 0.0};
}

// Rest pose: the toes are the lowest points of interest (the foot pitches down).
double expected_pelvis_height(const silo::body_dimensions& d) {
    silo::body_pose_frames f;
    silo::forward_kinematics(d, silo::rest_pose(), f);
    return -f.points[silo::index(silo::point_of_interest::l_toe)].y();
}

} // namespace

TEST_CASE("track export: root motion from the image mapping, pelvis height, times") {
    const track_motion t = retargeted_walk(30);
    const double h = expected_pelvis_height(t.dimensions);
    CHECK(h == doctest::Approx(silo::io::track_pelvis_height(t.dimensions)).epsilon(1e-12));
    CHECK(h > 0.9);
    CHECK(h < 1.1);
    CHECK(silo::io::track_reference_scale(t) == 201);
    for (std::size_t k : {std::size_t(0), std::size_t(7), std::size_t(29)}) {
        CHECK((silo::io::track_root_position(t, k) - expected_root(t, k, h)).norm() < 1e-12);
        CHECK(silo::io::track_time(t, k) == doctest::Approx(double(k) / 120));
    }
    // Image right = +X, image down = -Y.
    CHECK(silo::io::track_root_position(t, 29).x() == doctest::Approx(2.5 * 29 / 201));
    track_motion g = t;
    g.frame_numbers.resize(g.poses.size());
    for (std::size_t k = 0; k < g.poses.size(); ++k) g.frame_numbers[k] = 100 + 2 * k;
    CHECK(silo::io::track_time(g, 3) == doctest::Approx(106.0 / 120));
}

TEST_CASE("track export: BVH re-read by the project's reader reproduces forward kinematics on a retargeted CMU walk") {
    const track_motion t = retargeted_walk();
    REQUIRE(t.poses.size() == 344);
    const double h = expected_pelvis_height(t.dimensions);
    const fs::path dir = silo::test::fresh_temp_dir("track-bvh");
    for (const double units : {1.0, 100.0}) {
        CAPTURE(units);
        const fs::path out = dir / (units == 1 ? "track.bvh" : "track-cm.bvh");
        silo::io::track_bvh_options o;
        o.units_per_metre = units;
        std::string error;
        REQUIRE_MESSAGE(silo::io::write_track_bvh(t, out.string(), o, error), error);
        silo::io::motion m;
        const silo::io::parse_result r = silo::io::read_bvh_file(out.string(), m);
        REQUIRE_MESSAGE(r.ok(), r.description());
        REQUIRE(m.frame_count == t.poses.size());
        CHECK(m.frame_time == doctest::Approx(1.0 / 120).epsilon(1e-9));
        REQUIRE(m.joints.size() == silo::body_part_count + 5); // + End Sites: head top, hands, toes
        CHECK(m.root_rule == silo::io::root_offset_rule::add);
        // Which body-model point each BVH joint must be at.
        std::vector<int> part(m.joints.size(), -1);
        std::vector<silo::point_of_interest> tip(m.joints.size(), silo::point_of_interest::pelvis);
        for (std::size_t j = 0; j < m.joints.size(); ++j) {
            const silo::io::joint& jt = m.joints[j];
            const std::string name = jt.end_site ? m.joints[std::size_t(jt.parent)].name : jt.name;
            for (std::size_t p = 0; p < silo::body_part_count; ++p)
                if (silo::body_part_names[p] == name) part[j] = int(p);
            REQUIRE_MESSAGE(part[j] >= 0, jt.name);
            if (jt.end_site) {
                const auto bp = static_cast<silo::body_part>(part[j]);
                using poi = silo::point_of_interest;
                tip[j] = bp == silo::body_part::head     ? poi::head
                       : bp == silo::body_part::l_hand   ? poi::l_hand
                       : bp == silo::body_part::r_hand   ? poi::r_hand
                       : bp == silo::body_part::l_foot   ? poi::l_toe
                       : bp == silo::body_part::r_foot   ? poi::r_toe
                                                         : poi::pelvis;
                REQUIRE(tip[j] != poi::pelvis);
            }
        }
        double worst = 0;
        std::vector<Eigen::Vector3d> pos(m.joints.size());
        std::vector<Eigen::Isometry3d> scratch(m.joints.size());
        silo::body_pose_frames fk;
        for (std::size_t f = 0; f < m.frame_count; ++f) {
            silo::io::joint_positions(m, f, pos, scratch);
            silo::forward_kinematics(t.dimensions, t.poses[f], fk);
            const Eigen::Vector3d root = expected_root(t, f, h);
            for (std::size_t j = 0; j < m.joints.size(); ++j) {
                const Eigen::Vector3d model =
                    m.joints[j].end_site ? fk.points[silo::index(tip[j])] : fk.proximal[std::size_t(part[j])];
                worst = std::max(worst, (pos[j] / units - (root + model)).norm());
            }
        }
        MESSAGE("BVH (" << units << " units/m) vs forward kinematics, " << m.frame_count << " frames x "
                        << m.joints.size() << " joints: max " << worst << " m");
        CHECK(worst < 1e-3);
        CHECK(worst < 1e-6); // in fact limited only by %.9g
        // Euler angles are continuous: no channel jumps by half a turn between frames.
        double jump = 0;
        for (std::size_t f = 1; f < m.frame_count; ++f)
            for (std::size_t c = 3; c < m.channel_count; ++c)
                jump = std::max(jump, std::abs(m.frame(f)[c] - m.frame(f - 1)[c]));
        MESSAGE("largest rotation channel step between frames: " << jump << " deg");
        CHECK(jump < 90);
    }
    fs::remove_all(dir);
}

TEST_CASE("track export: glTF re-read with tinygltf: node world positions = forward kinematics; Khronos validator") {
    const track_motion t = retargeted_walk(120);
    const double h = expected_pelvis_height(t.dimensions);
    const fs::path dir = silo::test::fresh_temp_dir("track-gltf");
    for (const bool text : {false, true}) {
        CAPTURE(text);
        const fs::path out = dir / (text ? "track.gltf" : "track.glb");
        silo::io::track_gltf_options o;
        o.container = text ? silo::io::gltf_container::gltf_with_bin : silo::io::gltf_container::glb;
        std::string error;
        REQUIRE_MESSAGE(silo::io::write_track_gltf(t, out.string(), o, error), error);
        if (text) CHECK(fs::exists(dir / "track.bin"));
        tinygltf::Model model;
        REQUIRE(silo::test::load_gltf(out, model));
        REQUIRE(model.nodes.size() == silo::body_part_count + 1); // + the mesh node
        for (std::size_t i = 0; i < silo::body_part_count; ++i) CHECK(model.nodes[i].name == silo::body_part_names[i]);
        REQUIRE(model.skins.size() == 1);
        CHECK(model.skins[0].joints.size() == silo::body_part_count);
        REQUIRE(model.meshes.size() == 1);
        REQUIRE(model.animations.size() == 1);
        CHECK(model.animations[0].channels.size() == silo::body_part_count + 1); // rotations + root translation
        int nc = 0;
        const std::vector<float> times =
            silo::test::read_floats(model, model.animations[0].samplers.at(0).input, nc);
        REQUIRE(times.size() == t.poses.size());
        for (std::size_t k = 0; k < times.size(); ++k) CHECK(times[k] == doctest::Approx(double(k) / 120));
        double worst = 0;
        silo::body_pose_frames fk;
        for (std::size_t k = 0; k < t.poses.size(); ++k) {
            const std::vector<Eigen::Vector3d> w = silo::test::gltf_world_positions(model, k);
            silo::forward_kinematics(t.dimensions, t.poses[k], fk);
            const Eigen::Vector3d root = expected_root(t, k, h);
            for (std::size_t i = 0; i < silo::body_part_count; ++i)
                worst = std::max(worst, (w[i] - (root + fk.proximal[i])).norm());
        }
        MESSAGE("glTF node positions vs forward kinematics, " << t.poses.size() << " keys: max " << worst << " m");
        CHECK(worst < 1e-4);

        // The bind-pose mesh is the rest figure's part shapes: its outline seen from the
        // front matches the rest silhouette (render_silhouette at 100 px/m, feet at y = 0).
        const tinygltf::Primitive& prim = model.meshes[0].primitives.at(0);
        const tinygltf::Accessor& pa = model.accessors.at(std::size_t(prim.attributes.at("POSITION")));
        REQUIRE(pa.minValues.size() == 3);
        silo::body_pose_frames rest;
        silo::forward_kinematics(t.dimensions, silo::rest_pose(), rest);
        std::array<silo::part_shape, silo::body_part_count> shapes;
        silo::body_part_shapes(t.dimensions, rest, shapes);
        const double s = 100;
        const int W = 400, H = 300;
        silo::ortho_camera cam{0, 0, s, 200, 150};
        std::vector<std::uint8_t> mask(std::size_t(W) * H, 0);
        silo::render_silhouette(shapes, cam, silo::mutable_mask_view(mask.data(), W, H));
        int x0 = W, x1 = -1, y0 = H, y1 = -1;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                if (mask[std::size_t(y) * W + std::size_t(x)]) {
                    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
                }
        // Silhouette extent in metres (pelvis-relative), against the mesh's (pelvis at y = h).
        const double sil_left = (x0 - 200) / s, sil_right = (x1 + 1 - 200) / s;
        const double sil_top = (150 - y0) / s, sil_bottom = (150 - (y1 + 1)) / s;
        CHECK(std::abs(pa.minValues[0] - sil_left) < 0.02);
        CHECK(std::abs(pa.maxValues[0] - sil_right) < 0.02);
        CHECK(std::abs(pa.maxValues[1] - h - sil_top) < 0.02);
        CHECK(std::abs(pa.minValues[1] - h - sil_bottom) < 0.02);
        silo::test::run_gltf_validator(out);
    }
    fs::remove_all(dir);
}

TEST_CASE("track export: poses.csv round trip, header, and errors with line:column") {
    const track_motion t = retargeted_walk(5);
    std::string text, error;
    REQUIRE_MESSAGE(silo::io::format_poses_csv(t.poses, {}, text, error), error);
    std::string header = "frame";
    for (auto n : silo::pose_parameter_names) header += "," + std::string(n);
    CHECK(text.substr(0, text.find('\n')) == header);
    CHECK(text.substr(text.find('\n') + 1, 2) == "0,");
    std::vector<silo::pose_vector> poses;
    std::vector<std::size_t> frames;
    silo::io::parse_result r = silo::io::read_poses_csv(text, poses, frames, "poses.csv");
    REQUIRE_MESSAGE(r.ok(), r.description());
    REQUIRE(poses.size() == 5);
    CHECK(frames == std::vector<std::size_t>{0, 1, 2, 3, 4});
    for (std::size_t k = 0; k < 5; ++k)
        for (int i = 0; i < 38; ++i)
            CHECK(std::abs(poses[k][i] - t.poses[k][i]) <= 1e-8 * std::max(1.0, std::abs(t.poses[k][i])));

    SUBCASE("CRLF and no final newline are accepted; frame numbers are kept") {
        std::string crlf;
        std::vector<std::size_t> fn = {10, 11, 13, 20, 21};
        REQUIRE(silo::io::format_poses_csv(t.poses, fn, crlf, error));
        std::string out;
        for (char c : crlf) out += c == '\n' ? std::string("\r\n") : std::string(1, c);
        out.resize(out.size() - 2);
        r = silo::io::read_poses_csv(out, poses, frames, "poses.csv");
        REQUIRE_MESSAGE(r.ok(), r.description());
        CHECK(frames == fn);
    }
    // Each bad input: the status, line and column.
    struct bad_case {
        std::string name, text;
        silo::io::parse_status status;
        std::size_t line, column;
    };
    const std::string line2 = text.substr(text.find('\n') + 1, text.find('\n', text.find('\n') + 1) - text.find('\n') - 1);
    auto replace_field = [&](const std::string& line, std::size_t field, const std::string& with) {
        std::size_t a = 0;
        for (std::size_t i = 0; i < field; ++i) a = line.find(',', a) + 1;
        const std::size_t b = line.find(',', a);
        return line.substr(0, a) + with + (b == std::string::npos ? std::string() : line.substr(b));
    };
    auto column_of = [&](const std::string& line, std::size_t field) {
        std::size_t a = 0;
        for (std::size_t i = 0; i < field; ++i) a = line.find(',', a) + 1;
        return a + 1;
    };
    std::string bad_header = header;
    bad_header.replace(header.find("torso_roll"), 10, "torso_rool");
    const std::vector<bad_case> cases = {
        {"empty", "", silo::io::parse_status::unexpected_end, 1, 1},
        {"a misspelt header name", bad_header + "\n" + line2 + "\n", silo::io::parse_status::unexpected_token, 1,
         header.find("torso_roll") + 1},
        {"a short header", "frame,torso_yaw\n", silo::io::parse_status::count_mismatch, 1, 16},
        {"a bad number", header + "\n" + line2 + "\n" + replace_field(replace_field(line2, 0, "1"), 7, "1.5x") + "\n",
         silo::io::parse_status::bad_number, 3, column_of(line2, 7)},
        {"nan", header + "\n" + replace_field(line2, 3, "nan") + "\n", silo::io::parse_status::bad_number, 2,
         column_of(line2, 3)},
        {"a missing field", header + "\n" + line2.substr(0, line2.rfind(',')) + "\n",
         silo::io::parse_status::count_mismatch, 2, line2.rfind(',') + 1},
        {"an extra field", header + "\n" + line2 + ",7\n", silo::io::parse_status::count_mismatch, 2, line2.size() + 2},
        {"frames that do not increase", header + "\n" + line2 + "\n" + line2 + "\n",
         silo::io::parse_status::invalid_value, 3, 1},
        {"a negative frame", header + "\n" + replace_field(line2, 0, "-1") + "\n", silo::io::parse_status::bad_number,
         2, 1},
        {"a zero scale", header + "\n" + replace_field(line2, 38, "0") + "\n", silo::io::parse_status::invalid_value, 2,
         column_of(line2, 38)},
        {"a blank line", header + "\n\n" + line2 + "\n", silo::io::parse_status::unexpected_token, 2, 1},
    };
    for (const bad_case& c : cases) {
        CAPTURE(c.name);
        poses.assign(1, silo::rest_pose());
        r = silo::io::read_poses_csv(c.text, poses, frames, "poses.csv");
        INFO(r.description());
        CHECK(r.status == c.status);
        CHECK(r.line == c.line);
        CHECK(r.column == c.column);
        CHECK(r.description().rfind("poses.csv:" + std::to_string(c.line) + ":", 0) == 0);
        CHECK(poses.size() == 1); // untouched on failure
    }
}

TEST_CASE("track export: bad clips and failed writes leave no file") {
    const fs::path dir = silo::test::fresh_temp_dir("track-errors");
    track_motion t = retargeted_walk(4);
    std::string error;
    silo::io::track_gltf_options go;
    silo::io::track_bvh_options bo;
    SUBCASE("no poses") {
        t.poses.clear();
        CHECK_FALSE(silo::io::write_track_gltf(t, (dir / "x.glb").string(), go, error));
        CHECK(error.find("no poses") != std::string::npos);
    }
    SUBCASE("a zero scale") {
        t.poses[2][silo::index(pp::image_scale)] = 0;
        CHECK_FALSE(silo::io::write_track_bvh(t, (dir / "x.bvh").string(), bo, error));
        CHECK(error.find("pose 2: image_scale") != std::string::npos);
    }
    SUBCASE("a NaN angle") {
        t.poses[1][3] = std::nan("");
        CHECK_FALSE(silo::io::write_track_gltf(t, (dir / "x.glb").string(), go, error));
        CHECK(error.find("neck_flexion is not finite") != std::string::npos);
        CHECK_FALSE(silo::io::write_poses_csv((dir / "x.csv").string(), t.poses, {}, error));
        CHECK(error.find("x.csv") != std::string::npos);
    }
    SUBCASE("BVH of frames with a gap") {
        t.frame_numbers = {0, 1, 4, 5};
        CHECK_FALSE(silo::io::write_track_bvh(t, (dir / "x.bvh").string(), bo, error));
        CHECK(error.find("frames 2 to 3 are missing") != std::string::npos);
        // glTF keeps the times: fine.
        REQUIRE_MESSAGE(silo::io::write_track_gltf(t, (dir / "gap.glb").string(), go, error), error);
        fs::remove(dir / "gap.glb");
        error = "x";
    }
    SUBCASE("a folder that does not exist") {
        CHECK_FALSE(silo::io::write_track_bvh(t, (dir / "no" / "x.bvh").string(), bo, error));
        CHECK(error.find("does not exist") != std::string::npos);
        CHECK_FALSE(silo::io::write_poses_csv((dir / "no" / "x.csv").string(), t.poses, {}, error));
    }
    SUBCASE("the target is a folder") {
        fs::create_directories(dir / "x.bvh");
        CHECK_FALSE(silo::io::write_track_bvh(t, (dir / "x.bvh").string(), bo, error));
        fs::remove(dir / "x.bvh");
    }
    INFO(error);
    CHECK_FALSE(error.empty());
    CHECK(fs::is_empty(dir));
    fs::remove_all(dir);
}

TEST_CASE("track export: silo-gltf converts a poses.csv into .glb, .gltf and .bvh") {
    const fs::path tool = silo::test::tools_dir() / "silo-gltf";
    if (!fs::exists(tool)) {
        MESSAGE("silo-gltf not built (SILO_BUILD_TOOLS=OFF): skipping");
        return;
    }
    const fs::path dir = silo::test::fresh_temp_dir("track-tool");
    const track_motion t = retargeted_walk(50);
    std::string error;
    REQUIRE_MESSAGE(silo::io::write_poses_csv((dir / "poses.csv").string(), t.poses, {}, error), error);
    auto run = [&](const std::string& args) {
        return silo::test::run_command("'" + tool.string() + "' " + args);
    };
    const std::string csv = "'" + (dir / "poses.csv").string() + "'";
    SUBCASE("glb and bvh at --fps 30") {
        const auto r = run(csv + " -o '" + (dir / "track.glb").string() + "' --bvh '" + (dir / "track.bvh").string() +
                           "' --fps 30");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        CHECK(r.output.find("50 poses") != std::string::npos);
        silo::io::motion m;
        REQUIRE(silo::io::read_bvh_file((dir / "track.bvh").string(), m).ok());
        CHECK(m.frame_count == 50);
        CHECK(m.frame_time == doctest::Approx(1.0 / 30).epsilon(1e-9));
        tinygltf::Model model;
        REQUIRE(silo::test::load_gltf(dir / "track.glb", model));
        int nc = 0;
        const auto times = silo::test::read_floats(model, model.animations.at(0).samplers.at(0).input, nc);
        REQUIRE(times.size() == 50);
        CHECK(times[49] == doctest::Approx(49.0 / 30));
        silo::test::run_gltf_validator(dir / "track.glb");
    }
    SUBCASE("--gltf, and --bvh alone") {
        auto r = run(csv + " -o '" + (dir / "track.gltf").string() + "' --quiet");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        CHECK(r.output.empty());
        CHECK(fs::exists(dir / "track.bin"));
        r = run(csv + " --bvh '" + (dir / "only.bvh").string() + "'");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        CHECK(fs::exists(dir / "only.bvh"));
    }
    SUBCASE("a bad poses.csv: exit 1, the line and column, nothing written") {
        std::string text = silo::test::read_text(dir / "poses.csv");
        text.replace(text.rfind("\n", text.size() - 2) + 1, 2, "x");
        std::ofstream(dir / "bad.csv", std::ios::binary) << text;
        const auto r = run("'" + (dir / "bad.csv").string() + "' -o '" + (dir / "bad.glb").string() + "'");
        CHECK(r.exit_code == 1);
        CHECK_MESSAGE(r.output.find("bad.csv:51:1:") != std::string::npos, r.output);
        CHECK_FALSE(fs::exists(dir / "bad.glb"));
    }
    SUBCASE("usage: --bvh needs a poses.csv; a poses.csv needs an output") {
        auto r = run("'" + walk_bvh.string() + "' -o '" + (dir / "x.glb").string() + "' --bvh '" +
                     (dir / "x.bvh").string() + "'");
        CHECK(r.exit_code == 2);
        CHECK(r.output.find("--bvh") != std::string::npos);
        r = run(csv);
        CHECK(r.exit_code == 2);
        CHECK_FALSE(fs::exists(dir / "x.glb"));
    }
    fs::remove_all(dir);
}

TEST_CASE("track export: the pinned glTF-Validator's lock file records no download addresses") {
    const fs::path dir = silo::test::source_dir() / "tests" / "gltf-validator";
    const std::string lock_text = silo::test::read_text(dir / "package-lock.json");
    const nlohmann::json lock = nlohmann::json::parse(lock_text, nullptr, false);
    const nlohmann::json pkg = nlohmann::json::parse(silo::test::read_text(dir / "package.json"), nullptr, false);
    REQUIRE_FALSE(lock.is_discarded());
    REQUIRE_FALSE(pkg.is_discarded());
    CHECK(lock_text.find("\"resolved\"") == std::string::npos);
    CHECK(lock_text.find("://") == std::string::npos);
    const std::string pinned = pkg["dependencies"]["gltf-validator"].get<std::string>();
    CHECK(lock["packages"]["node_modules/gltf-validator"]["version"] == pinned);
    CHECK(lock["packages"]["node_modules/gltf-validator"].contains("integrity"));
    // So that a later `npm install` there keeps it that way.
    CHECK(silo::test::read_text(dir / ".npmrc").find("omit-lockfile-registry-resolved=true") != std::string::npos);
}
