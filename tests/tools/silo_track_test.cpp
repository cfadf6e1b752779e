// silo-track and silo-eval, run as a user runs them: a real held-out walk rendered by silo-render,
// a small library built by silo-pack, every output checked by an independent reader.
#include "io/gltf_validation.hpp"
#include "support.hpp"

#include "silo/io/mocap_file.hpp"
#include "silo/io/motion.hpp"
#include "silo/io/points_json.hpp"
#include "silo/io/track_export.hpp"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <filesystem>
#include <string>

namespace fs = std::filesystem;

namespace {

std::string tool(const char* name) { return "'" + (silo::test::tools_dir() / name).string() + "' "; }
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

} // namespace

TEST_CASE("silo-track: masks of a held-out walk -> poses, points, report, glTF, BVH, overlays; silo-eval scores them") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-track-walk");
    const fs::path src = silo::test::source_dir();
    const fs::path lib = dir / "walk.silo", masks = dir / "masks", out = dir / "track";
    // Library: the two walks 02_01 and 05_01, 12 azimuths (fast to build).
    auto r = silo::test::run_command(tool("silo-pack") + q(src / "data/mocap/asf-amc/02/02_01.amc") + " " +
                                     q(src / "data/mocap/asf-amc/05/05_01.amc") + " --azimuths 12 --quiet -o " + q(lib));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command(tool("silo-render") + q(src / "data/eval/mocap/asf-amc/16/16_15.amc") +
                                " --frames 30 --azimuth 90 --size 480x240 --quiet -o " + q(masks));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command(tool("silo-track") + q(masks) + " -l " + q(lib) + " -o " + q(out) + " --quiet --gltf");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    for (const char* f : {"poses.csv", "points20.json", "report.json", "track.glb", "track.gltf", "track.bin", "track.bvh",
                          "overlays.png", "energy.svg", "overlays/overlay_00029.png"})
        CHECK_MESSAGE(fs::exists(out / f), f);

    // report.json: one entry per frame, and the fitted silhouettes overlap the observed ones.
    const nlohmann::json rep = nlohmann::json::parse(silo::test::read_text(out / "report.json"));
    REQUIRE(rep["per_frame"].size() == 30);
    CHECK(rep["skipped_frames"] == 0);
    CHECK(rep["mean_iou"].get<double>() > 0.6);

    // poses.csv re-read by the project's reader, BVH re-read: 30 frames each.
    std::vector<silo::pose_vector> poses;
    std::vector<std::size_t> numbers;
    REQUIRE(silo::io::read_poses_csv_file((out / "poses.csv").string(), poses, numbers));
    CHECK(poses.size() == 30);
    silo::io::motion m;
    REQUIRE(silo::io::read_mocap_file((out / "track.bvh").string(), m, {}));
    CHECK(m.frame_count == 30);

    // The glTF parses and, where the Khronos validator is installed, has no errors or warnings.
    tinygltf::Model model;
    CHECK(silo::test::load_gltf(out / "track.glb", model));
    silo::test::run_gltf_validator(out / "track.glb");

    // silo-eval: the paper's metric; loose bounds (a 2-walk, 12-view library), the figures of
    // record are in docs/tracking-synthetic.md.
    r = silo::test::run_command(tool("silo-eval") + q(out / "points20.json") + " " + q(masks / "truth.json") + " --json");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const nlohmann::json ev = nlohmann::json::parse(r.output);
    CHECK(ev["frames"] == 30);
    CHECK(ev["overall"]["horizontal"].get<double>() < 15.0);
    CHECK(ev["overall"]["vertical"].get<double>() < 8.0);
    // Scoring the truth against itself gives zero.
    r = silo::test::run_command(tool("silo-eval") + q(masks / "truth.json") + " " + q(masks / "truth.json") + " --json");
    REQUIRE(r.exit_code == 0);
    CHECK(nlohmann::json::parse(r.output)["overall"]["horizontal"].get<double>() == doctest::Approx(0.0));
}

TEST_CASE("silo-track: bad input gives a message and a non-zero exit") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-track-bad");
    fs::create_directories(dir / "empty");
    auto r = silo::test::run_command(tool("silo-track") + q(dir / "empty") + " -l " + q(dir / "none.silo") + " -o " + q(dir / "o"));
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("none.silo") != std::string::npos);
    r = silo::test::run_command(tool("silo-track") + q(dir / "empty"));
    CHECK(r.exit_code != 0);
    r = silo::test::run_command(tool("silo-eval") + q(dir / "missing.json") + " " + q(dir / "missing.json"));
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("missing.json") != std::string::npos);
    CHECK(!fs::exists(dir / "o"));
}
