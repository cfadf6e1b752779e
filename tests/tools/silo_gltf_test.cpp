// silo-gltf, run as a user runs it: exit codes, messages, outputs.
#include "io/gltf_validation.hpp"
#include "support.hpp"

#include "silo/io/mocap_file.hpp"
#include "silo/io/motion.hpp"

#include <tiny_gltf.h>

#include <filesystem>
#include <string>


namespace fs = std::filesystem;

namespace {

silo::test::run_result run(const std::string& args) {
    std::string cmd = "'";
    cmd += (silo::test::tools_dir() / "silo-gltf").string();
    cmd += "' ";
    cmd += args;
    return silo::test::run_command(cmd);
}

bool have_tool() { return fs::exists(silo::test::tools_dir() / "silo-gltf"); }

fs::path temp_dir(const char* name) { return silo::test::fresh_temp_dir(std::string("gltf-tool-") + name); }

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

const fs::path bvh = silo::test::source_dir() / "data/mocap/bvh/cgspeed-mb/02_01.bvh";
const fs::path amc = silo::test::source_dir() / "data/mocap/asf-amc/09/09_06.amc";

} // namespace

TEST_CASE("gltf: silo-gltf usage errors exit 2, bad input exits 1, nothing is written") {
    if (!have_tool()) {
        MESSAGE("silo-gltf not built (SILO_BUILD_TOOLS=OFF): skipping");
        return;
    }
    const fs::path dir = temp_dir("usage");
    const auto help = run("--help");
    CHECK(help.exit_code == 0);
    CHECK(help.output.find("Examples:") != std::string::npos);
    CHECK(help.output.find("--every K") != std::string::npos);

    const std::string out = quoted(dir / "x.glb");
    struct usage_case {
        std::string args, says;
    };
    const usage_case usage[] = {
        {"", "missing input"},
        {quoted(bvh), "missing -o"},
        {quoted(bvh) + " -o " + quoted(dir / "x.obj"), "must end in .glb"},
        {quoted(bvh) + " -o " + out + " --gltf", "must end in .gltf"},
        {quoted(bvh) + " -o " + out + " --every 0", "--every"},
        {quoted(bvh) + " -o " + out + " --scale -1", "--scale"},
        {quoted(bvh) + " -o " + out + " --frobnicate", "unknown option"},
        {quoted(bvh) + " " + quoted(amc) + " -o " + out, "more than one input"},
        {quoted(bvh) + " -o", "needs a value"},
    };
    for (const usage_case& u : usage) {
        CAPTURE(u.args);
        const auto r = run(u.args);
        CHECK(r.exit_code == 2);
        CHECK_MESSAGE(r.output.find(u.says) != std::string::npos, r.output);
    }
    const auto missing = run(quoted(dir / "nope.bvh") + " -o " + out);
    CHECK(missing.exit_code == 1);
    CHECK(missing.output.find("nope.bvh") != std::string::npos);
    const auto not_mocap = run(quoted(dir / "x.txt") + " -o " + out);
    CHECK(not_mocap.exit_code == 1);
    const auto no_folder = run(quoted(bvh) + " -o " + quoted(dir / "no" / "x.glb"));
    CHECK(no_folder.exit_code == 1);
    CHECK(no_folder.output.find("does not exist") != std::string::npos);
    CHECK(fs::is_empty(dir));
    fs::remove_all(dir);
}

TEST_CASE("gltf: silo-gltf converts BVH (scaled, every 4th frame) and AMC (.gltf) into valid files") {
    if (!have_tool()) {
        MESSAGE("silo-gltf not built (SILO_BUILD_TOOLS=OFF): skipping");
        return;
    }
    const fs::path dir = temp_dir("convert");
    SUBCASE("BVH to .glb, --scale, --every") {
        const fs::path out = dir / "walk.glb";
        const auto r = run(quoted(bvh) + " -o " + quoted(out) + " --scale 0.056444 --every 4");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        CHECK(r.output.find("86 of 344 frames") != std::string::npos);
        CHECK(r.output.find("note:") == std::string::npos); // the unit is given
        tinygltf::Model model;
        REQUIRE(silo::test::load_gltf(out, model));
        REQUIRE(model.animations.size() == 1);
        CHECK(model.animations[0].name == "02_01");
        CHECK(model.accessors.at(std::size_t(model.animations[0].samplers.at(0).input)).count == 86);
        silo::io::motion m;
        REQUIRE(silo::io::read_mocap_file(bvh.string(), m).ok());
        for (std::size_t k : {std::size_t(0), std::size_t(40), std::size_t(85)}) {
            const auto gw = silo::test::gltf_world_positions(model, k);
            const auto mp = silo::io::joint_positions(m, 4 * k);
            for (std::size_t j = 0; j < m.joints.size(); ++j) CHECK((gw[j] - 0.056444 * mp[j]).norm() < 1e-5);
        }
        silo::test::run_gltf_validator(out);
    }
    SUBCASE("BVH without --scale says that the unit is unknown") {
        const auto r = run(quoted(bvh) + " -o " + quoted(dir / "big.glb"));
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        CHECK(r.output.find("note:") != std::string::npos);
        CHECK(r.output.find("--scale") != std::string::npos);
    }
    SUBCASE("AMC to .gltf + .bin (ASF found beside it, metres from :units)") {
        const fs::path out = dir / "run.gltf";
        const auto r = run(quoted(amc) + " -o " + quoted(out) + " --gltf --quiet");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        CHECK(r.output.empty());
        CHECK(fs::exists(dir / "run.bin"));
        tinygltf::Model model;
        REQUIRE(silo::test::load_gltf(out, model));
        CHECK(model.buffers.at(0).uri == "run.bin");
        silo::test::run_gltf_validator(out);
    }
    SUBCASE("--no-mesh: the skeleton and its animation only") {
        const fs::path out = dir / "bones.glb";
        const auto r = run(quoted(amc) + " -o " + quoted(out) + " --no-mesh");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        tinygltf::Model model;
        REQUIRE(silo::test::load_gltf(out, model));
        CHECK(model.meshes.empty());
        CHECK(model.skins.empty());
        silo::io::motion m;
        REQUIRE(silo::io::read_mocap_file(amc.string(), m).ok());
        CHECK(model.nodes.size() == m.joints.size());
        silo::test::run_gltf_validator(out);
    }
    fs::remove_all(dir);
}
