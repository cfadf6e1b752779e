// silo-track in the world (world_stage.hpp and silo/track/world_placement.hpp, foot_contacts.hpp,
// foot_lock.hpp, gait_summary.hpp): run as a user runs it, its track.glb and track.bvh read by an
// independent reader, three.js (tests/three-reader/check_track.mjs: GLTFLoader, BVHLoader,
// AnimationMixer, skinned vertices), and checked against silo-render's truth and the floor.
// Cost: the default library (silo-pack data/mocap, ~5 s), a 90-frame rendered walk, and the four
// shared CASIA-B clips (~1.5 s each with ffmpeg); ~25 s in all on 2 cores.
#include "io/gltf_validation.hpp"
#include "support.hpp"

#include "silo/io/frame_source.hpp"
#include "silo/track/foot_contacts.hpp"
#include "silo/track/foot_lock.hpp"
#include "silo/track/gait_summary.hpp"
#include "silo/track/world_placement.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string tool(const char* name) { return "'" + (silo::test::tools_dir() / name).string() + "' "; }
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

using silo::test::default_library;

bool three_installed() {
    const fs::path dir = silo::test::source_dir() / "tests" / "three-reader";
    return std::system("command -v node > /dev/null 2>&1") == 0 && fs::exists(dir / "node_modules" / "three" / "package.json");
}

// check_track.mjs on OUT; returns its JSON (exit code checked by the caller).
nlohmann::json three_check(const fs::path& out, const std::string& extra, int& rc) {
    const auto r = silo::test::run_command("node " + q(silo::test::source_dir() / "tests/three-reader/check_track.mjs") + " " +
                                           q(out) + " " + extra);
    rc = r.exit_code;
    const std::string line = r.output.substr(0, r.output.find('\n'));
    MESSAGE("three.js: " << line);
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    REQUIRE_MESSAGE(!j.is_discarded(), r.output);
    return j;
}

std::vector<std::string> lines_of(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::string> v;
    for (std::string s; std::getline(in, s);) v.push_back(s);
    return v;
}

} // namespace

TEST_CASE("world placement: a standing figure, level ground, no motion: on the floor, in place, no contact slides") {
    // The rest pose with the legs down (hips 0: straight), seen at 80 px per model metre.
    const silo::body_dimensions body = silo::standard_body_dimensions();
    const std::size_t n = 20;
    std::vector<silo::pose_vector> poses(n, silo::rest_pose());
    std::vector<std::uint8_t> tracked(n, 1), cut(n, 0);
    tracked[0] = tracked[n - 1] = 0; // not tracked: not animated
    cut[5] = 1;                      // cut by the edge: held
    std::vector<Eigen::Vector2d> bottoms(n);
    for (std::size_t f = 0; f < n; ++f) {
        poses[f][silo::index(silo::pose_parameter::image_tx)] = 100;
        poses[f][silo::index(silo::pose_parameter::image_ty)] = 120;
        poses[f][silo::index(silo::pose_parameter::image_scale)] = f == 5 ? 40 : 80; // the cut frame's scale is wrong
        bottoms[f] = {100, 120 + 80 * -silo::detail::lowest_sole_y(body, silo::rest_pose())};
    }
    std::vector<double> scratch(silo::world_scratch_size(n));
    std::vector<Eigen::Vector3d> roots(n);
    std::vector<std::uint8_t> flags(n);
    std::vector<silo::contact_flags> contacts(n);
    std::vector<silo::frame_soles> soles(n);
    silo::world_clip clip;
    silo::world_placement_options o;
    o.stature = 1.60;
    REQUIRE(silo::place_in_world(body, poses, tracked, cut, bottoms, 25, o, scratch, roots, flags, contacts, soles, clip) ==
            silo::world_status::ok);
    CHECK(clip.first == 1);
    CHECK(clip.last == n - 2);
    CHECK(!(flags[0] & silo::world_animated));
    CHECK((flags[5] & silo::world_held));
    CHECK(clip.model_scale == doctest::Approx(80)); // the cut frame did not move the scale
    CHECK(clip.metres_per_model == doctest::Approx(1.60 / 1.75));
    for (std::size_t f = 1; f + 1 < n; ++f) {
        CHECK(std::abs(soles[f].lowest_y()) < 1e-9); // on the floor, the held frame too
        CHECK(std::abs(roots[f].x()) < 1e-9);
        CHECK(contacts[f] == (f == 5 ? 0 : 3)); // both feet down, but not in the frame not seen whole
    }
    std::vector<silo::foot_contact> list(8);
    const std::size_t c = silo::list_foot_contacts(soles, contacts, list);
    REQUIRE(c == 4); // each foot: frames 1-4 and 6-18
    for (std::size_t i = 0; i < c; ++i) CHECK(list[i].skate < 1e-9);
}

TEST_CASE("silo-track in the world: a rendered walk stands on the floor and walks at the true speed and stride (three.js)") {
    const fs::path dir = silo::test::fresh_temp_dir("world-walk");
    const fs::path masks = dir / "masks", out = dir / "track", out160 = dir / "track160";
    auto r = silo::test::run_command(tool("silo-render") + q(silo::test::source_dir() / "data/eval/mocap/asf-amc/16/16_15.amc") +
                                     " --frames 90 --every 4 --azimuth 90 --size 480x240 --quiet -o " + q(masks));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command(tool("silo-track") + q(masks) + " -l " + q(default_library()) + " -o " + q(out) +
                                " --fps 30 --no-overlays --quiet --summary");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    MESSAGE(r.output);
    for (const char* row : {"frames tracked", "mean IoU", "speed", "stride length", "cadence"})
        CHECK_MESSAGE(r.output.find(row) != std::string::npos, row);
    const nlohmann::json rep = nlohmann::json::parse(silo::test::read_text(out / "report.json"));
    CHECK(rep["gait"]["walk"] == true);
    CHECK(rep["world"]["on_floor_fraction"].get<double>() >= 0.95);
    // trajectory.csv: a header and one row per animated frame, time from 0 at 1/fps.
    const auto traj = lines_of(out / "trajectory.csv");
    REQUIRE(traj.size() == 1 + rep["world"]["animated_frames"].get<std::size_t>());
    CHECK(traj[0] == "frame,time,x,z,heading,speed");
    CHECK(traj[1].rfind("0,0,0,", 0) == 0);
    silo::test::run_gltf_validator(out / "track.glb");
    if (!three_installed()) {
        MESSAGE("three.js not installed (cd tests/three-reader && npm ci): not reading track.glb / track.bvh independently");
        return;
    }
    int rc = 0;
    const nlohmann::json j = three_check(out, "--truth " + q(masks / "truth.json") + " --truth-fps 30", rc);
    CHECK_MESSAGE(rc == 0, j.dump());
    CHECK(j["on_floor_fraction"].get<double>() == 1.0);
    CHECK(j["bvh_vs_gltf_max_m"].get<double>() < 1e-3);
    // The figure of a person of 1.60 m: everything in metres scales by 1.60 / 1.75.
    r = silo::test::run_command(tool("silo-track") + q(masks) + " -l " + q(default_library()) + " -o " + q(out160) +
                                " --fps 30 --no-overlays --quiet --stature 1.6");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    // No truth at this stature: the jump limit is the pelvis's alone (the feet's limit comes from
    // the truth, at 1.75 m).
    const nlohmann::json j160 = three_check(out160, "--jumps pelvis", rc);
    CHECK(rc == 0);
    CHECK(j160["speed_glb"].get<double>() == doctest::Approx(j["speed_glb"].get<double>() * 1.60 / 1.75).epsilon(1e-3));
}

TEST_CASE("silo-track in the world: CASIA-B walks stand on the floor (three.js), glb and bvh agree") {
    std::string skip;
    const fs::path casia = silo::test::casia_b_dir(skip);
    if (casia.empty()) {
        MESSAGE(skip);
        return;
    }
    const fs::path dir = silo::test::fresh_temp_dir("world-casia");
    for (const char* clip : {"001-nm-01", "001-bg-01", "001-cl-01", "002-nm-01"}) {
        CAPTURE(clip);
        const fs::path out = dir / clip;
        const auto r = silo::test::run_command(tool("silo-track") + q(casia / (std::string(clip) + "-090.avi")) + " -l " +
                                               q(default_library()) + " -o " + q(out) + " --background plate:" +
                                               q(casia / "001-bkgrd-090.avi") + " --no-overlays --quiet");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        const nlohmann::json rep = nlohmann::json::parse(silo::test::read_text(out / "report.json"));
        // The target: the lowest foot within 3 cm of the floor in >= 95% of the tracked frames (all four
        // walks measure 1.0, docs/world-placement.md).
        CHECK(rep["world"]["on_floor_fraction"].get<double>() >= 0.95);
        CHECK(rep["world"]["elevation_deg"].get<double>() == 0.0); // a walk across a level view
        // Not frozen: the first animated frame is the first tracked one.
        const std::size_t first = rep["world"]["first_frame"];
        CHECK(rep["per_frame"][first]["status"] == "ok");
        if (first > 0) CHECK(rep["per_frame"][first - 1]["animated"] == false);
        if (!three_installed()) continue;
        int rc = 0;
        const nlohmann::json j = three_check(out, "--jumps pelvis", rc);
        // Jumps are reported, not required here: the tracker's flips and leg swaps on real video move
        // single joints (docs/world-placement.md); the floor and the two files' agreement are required.
        CHECK(j["on_floor_fraction"].get<double>() == 1.0); // every contact frame
        CHECK(j["bvh_vs_gltf_max_m"].get<double>() < 1e-3);
        CHECK(j["speed_bvh"].get<double>() == doctest::Approx(j["speed_glb"].get<double>()).epsilon(1e-4));
    }
}
