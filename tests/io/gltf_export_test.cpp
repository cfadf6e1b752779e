// glTF export: the bundled CMU motions (BVH and ASF/AMC) to .glb and .gltf,
// read back with tinygltf, animated node world positions recomputed here from
// the glTF TRS and compared with joint_positions(); the Khronos glTF-Validator
// when it is installed (tests/gltf-validator: `npm ci`).
#include "gltf_validation.hpp"
#include "support.hpp"

#include "silo/io/gltf_export.hpp"
#include "silo/io/mocap_file.hpp"

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using silo::test::gltf_world_positions;
using silo::test::read_floats;
using silo::io::animated_skeleton;
using silo::io::gltf_container;

namespace {

fs::path temp_dir(const char* name) {
    const fs::path d = fs::temp_directory_path() / (std::string("silo-test-gltf-") + name + "-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

} // namespace

TEST_CASE("gltf: bundled BVH and AMC export, re-read with tinygltf, FK agrees with joint_positions") {
    struct input {
        const char* file;
        gltf_container container;
        const char* out;
        std::size_t every;
    };
    const input inputs[] = {
        {"data/mocap/bvh/cgspeed-mb/02_01.bvh", gltf_container::glb, "02_01-bvh.glb", 1},
        {"data/mocap/bvh/cgspeed-mb/02_01.bvh", gltf_container::gltf_with_bin, "02_01-bvh.gltf", 3},
        {"data/mocap/asf-amc/09/09_06.amc", gltf_container::glb, "09_06.glb", 2},
        {"data/mocap/asf-amc/09/09_06.amc", gltf_container::gltf_with_bin, "09_06 run.gltf", 1},
    };
    const fs::path dir = temp_dir("bundled");
    double worst = 0;
    for (const input& in : inputs) {
        const std::string out_name = in.out;
        CAPTURE(out_name);
        silo::io::motion m;
        const silo::io::parse_result pr = silo::io::read_mocap_file((silo::test::source_dir() / in.file).string(), m);
        REQUIRE_MESSAGE(pr.ok(), pr.description());
        silo::io::motion_gltf_options o;
        o.every = in.every;
        o.gltf.container = in.container;
        const fs::path out = dir / in.out;
        std::string error;
        REQUIRE_MESSAGE(silo::io::export_motion_gltf(m, out.string(), error, o), error);

        // Only the outputs are left: no temporary files.
        for (const auto& e : fs::directory_iterator(dir))
            CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
        if (in.container == gltf_container::gltf_with_bin) CHECK(fs::exists(fs::path(out).replace_extension(".bin")));

        tinygltf::Model model;
        REQUIRE(silo::test::load_gltf(out, model));
        const std::size_t nj = m.joints.size(), frames = (m.frame_count + in.every - 1) / in.every;
        CHECK(model.asset.generator == "silo");
        CHECK(model.asset.version == "2.0");
        REQUIRE(model.nodes.size() == nj + 1); // a node per joint + the skinned mesh node
        for (std::size_t j = 0; j < nj; ++j) CHECK(model.nodes[j].name == m.joints[j].name);
        REQUIRE(model.skins.size() == 1);
        CHECK(model.skins[0].joints.size() == nj);
        CHECK(model.accessors.at(static_cast<std::size_t>(model.skins[0].inverseBindMatrices)).count == nj);
        REQUIRE(model.meshes.size() == 1);
        const tinygltf::Primitive& prim = model.meshes[0].primitives.at(0);
        CHECK(prim.attributes.count("JOINTS_0") == 1);
        CHECK(prim.attributes.count("WEIGHTS_0") == 1);
        CHECK(model.nodes[nj].mesh == 0);
        CHECK(model.nodes[nj].skin == 0);

        std::size_t rotating = 0, moving = 0;
        for (const silo::io::joint& jt : m.joints) {
            bool r = false, t = false;
            for (silo::io::channel_type c : jt.channels) (silo::io::is_rotation(c) ? r : t) = true;
            rotating += r;
            moving += t;
        }
        REQUIRE(model.animations.size() == 1);
        const tinygltf::Animation& anim = model.animations[0];
        CHECK(anim.samplers.size() == rotating + moving);
        CHECK(anim.channels.size() == rotating + moving);
        for (const tinygltf::AnimationSampler& smp : anim.samplers) {
            CHECK(smp.interpolation == "LINEAR");
            CHECK(model.accessors.at(static_cast<std::size_t>(smp.input)).count == frames);
            CHECK(model.accessors.at(static_cast<std::size_t>(smp.output)).count == frames);
        }
        int nc = 0;
        const std::vector<float> times = read_floats(model, anim.samplers.at(0).input, nc);
        CHECK(times.back() == doctest::Approx(double((frames - 1) * in.every) * m.frame_time).epsilon(1e-6));

        // World positions of the animated nodes at several keys = joint_positions(m, f) * scale.
        const double scale = silo::io::motion_export_scale(m, o);
        CHECK(scale == (m.meters_per_unit > 0 ? m.meters_per_unit : 1.0));
        for (std::size_t k : {std::size_t(0), std::size_t(1), frames / 3, frames / 2, frames - 1}) {
            const std::vector<Eigen::Vector3d> gw = gltf_world_positions(model, k);
            const std::vector<Eigen::Vector3d> mp = silo::io::joint_positions(m, k * in.every);
            for (std::size_t j = 0; j < nj; ++j) {
                const double e = (gw[j] / scale - mp[j]).norm(); // in file units
                worst = std::max(worst, e);
                CHECK_MESSAGE(e <= 1e-4, "key " << k << " joint " << m.joints[j].name << ": " << e);
            }
        }
        silo::test::run_gltf_validator(out);
    }
    MESSAGE("largest glTF-vs-joint_positions difference: " << worst << " file units");
    fs::remove_all(dir);
}

namespace {

// Two joints, a box and a capsule; joint 1 has a translation channel too.
animated_skeleton small_skeleton() {
    animated_skeleton s;
    s.joints.resize(2);
    s.joints[0].name = "base";
    s.joints[0].animate_translation = true;
    s.joints[1].name = "arm";
    s.joints[1].parent = 0;
    s.joints[1].rest_translation = {0, 1, 0};
    s.joints[1].animate_translation = true;
    s.resize_frames(3);
    for (std::size_t f = 0; f < 3; ++f) {
        s.times[f] = 0.5 * double(f);
        s.rotation(f, 0) = Eigen::AngleAxisd(0.3 * double(f), Eigen::Vector3d::UnitY());
        s.rotation(f, 1) = Eigen::AngleAxisd(-0.4 * double(f), Eigen::Vector3d::UnitZ());
        s.translation(f, 0) = {0.1 * double(f), 0, 0};
        s.translation(f, 1) = {0, 1 + 0.1 * double(f), 0};
    }
    silo::io::joint_part box;
    box.joint = 0;
    box.shape = silo::io::part_shape::box;
    box.b = {0, 1, 0};
    box.radius_a = 0.2;
    box.radius_b = 0.1;
    silo::io::joint_part cap;
    cap.joint = 1;
    cap.b = {0.8, 0, 0};
    cap.radius_a = 0.1;
    cap.radius_b = 0.05;
    cap.color = {0.2f, 0.4f, 0.9f};
    s.parts = {box, cap};
    return s;
}

} // namespace

TEST_CASE("gltf: a hand-made skeleton with a box and a capsule") {
    const animated_skeleton s = small_skeleton();
    REQUIRE(silo::io::check_animated_skeleton(s).empty());
    std::vector<unsigned char> glb;
    std::string error;
    REQUIRE_MESSAGE(silo::io::write_glb(s, glb, error), error);
    REQUIRE(glb.size() > 20);
    CHECK(std::memcmp(glb.data(), "glTF", 4) == 0);
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    REQUIRE_MESSAGE(loader.LoadBinaryFromMemory(&model, &err, &warn, glb.data(), static_cast<unsigned>(glb.size())),
                    err);
    CHECK(model.nodes.size() == 3);
    CHECK(model.animations.at(0).channels.size() == 4);
    for (std::size_t k = 0; k < 3; ++k) {
        const std::vector<Eigen::Vector3d> w = gltf_world_positions(model, k);
        const Eigen::Vector3d expect = s.translation(k, 0) + s.rotation(k, 0) * s.translation(k, 1);
        CHECK((w[1] - expect).norm() < 1e-6);
    }
    const fs::path dir = temp_dir("small");
    REQUIRE_MESSAGE(silo::io::export_gltf(s, (dir / "small.glb").string(), error), error);
    silo::test::run_gltf_validator(dir / "small.glb");
    fs::remove_all(dir);
}

TEST_CASE("gltf: bad input and failed writes leave no file") {
    const fs::path dir = temp_dir("errors");
    std::string error;
    SUBCASE("a parent after its child") {
        animated_skeleton s = small_skeleton();
        s.joints[1].parent = 1;
        CHECK(silo::io::check_animated_skeleton(s).find("parent") != std::string::npos);
        CHECK_FALSE(silo::io::export_gltf(s, (dir / "x.glb").string(), error));
        CHECK(error.find("parent") != std::string::npos);
    }
    SUBCASE("times that do not increase") {
        animated_skeleton s = small_skeleton();
        s.times[2] = s.times[1];
        CHECK_FALSE(silo::io::export_gltf(s, (dir / "x.glb").string(), error));
        CHECK(error.find("increase") != std::string::npos);
    }
    SUBCASE("frames missing") {
        animated_skeleton s = small_skeleton();
        s.rotations.pop_back();
        CHECK_FALSE(silo::io::export_gltf(s, (dir / "x.glb").string(), error));
    }
    SUBCASE("a zero radius") {
        animated_skeleton s = small_skeleton();
        s.parts[0].radius_b = 0;
        CHECK_FALSE(silo::io::export_gltf(s, (dir / "x.glb").string(), error));
        CHECK(error.find("radii") != std::string::npos);
    }
    SUBCASE("a folder that does not exist") {
        CHECK_FALSE(silo::io::export_gltf(small_skeleton(), (dir / "no" / "x.glb").string(), error));
        CHECK(error.find("does not exist") != std::string::npos);
    }
    SUBCASE("the target is a folder") {
        fs::create_directories(dir / "x.glb");
        CHECK_FALSE(silo::io::export_gltf(small_skeleton(), (dir / "x.glb").string(), error));
        CHECK(fs::is_directory(dir / "x.glb"));
        fs::remove(dir / "x.glb");
    }
    SUBCASE(".gltf whose .gltf cannot be renamed into place") {
        silo::io::gltf_export_options o;
        o.container = gltf_container::gltf_with_bin;
        fs::create_directories(dir / "x.gltf");
        CHECK_FALSE(silo::io::export_gltf(small_skeleton(), (dir / "x.gltf").string(), error, o));
        CHECK_FALSE(fs::exists(dir / "x.bin"));
        fs::remove(dir / "x.gltf");
    }
    INFO(error);
    CHECK_FALSE(error.empty());
    CHECK(fs::is_empty(dir));
    fs::remove_all(dir);
}
