// Test helpers for glTF files: load with tinygltf, read float accessors, recompute node world
// positions from the glTF alone (TRS + the animation at a key), and run the
// Khronos glTF-Validator when it is installed (tests/gltf-validator: npm ci).
#pragma once

#include "support.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace silo::test {

/// Load a .glb (LoadBinaryFromFile) or .gltf (LoadASCIIFromFile); tinygltf must not warn.
inline bool load_gltf(const std::filesystem::path& file, tinygltf::Model& model) {
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    const bool ok = file.extension() == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                                               : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
    INFO("tinygltf: ", err, warn);
    CHECK(warn.empty());
    return ok;
}

/// Elements of a float accessor, `components` per element.
inline std::vector<float> read_floats(const tinygltf::Model& m, int accessor, int& components) {
    const tinygltf::Accessor& a = m.accessors.at(static_cast<std::size_t>(accessor));
    const tinygltf::BufferView& bv = m.bufferViews.at(static_cast<std::size_t>(a.bufferView));
    const tinygltf::Buffer& b = m.buffers.at(static_cast<std::size_t>(bv.buffer));
    REQUIRE(a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT);
    components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    const std::size_t stride = static_cast<std::size_t>(a.ByteStride(bv));
    const std::size_t start = bv.byteOffset + a.byteOffset;
    REQUIRE(start + (a.count == 0 ? 0 : (a.count - 1) * stride + 4 * std::size_t(components)) <= b.data.size());
    std::vector<float> out(a.count * std::size_t(components));
    for (std::size_t i = 0; i < a.count; ++i)
        std::memcpy(&out[i * std::size_t(components)], &b.data[start + i * stride], 4 * std::size_t(components));
    return out;
}

/// World positions of the nodes at keyframe k, computed from the glTF alone:
/// node TRS, overridden by the animation's output at key k, composed down the
/// node tree from the scene roots.
inline std::vector<Eigen::Vector3d> gltf_world_positions(const tinygltf::Model& m, std::size_t k) {
    const std::size_t nn = m.nodes.size();
    std::vector<Eigen::Vector3d> t(nn, Eigen::Vector3d::Zero()), s(nn, Eigen::Vector3d::Ones());
    std::vector<Eigen::Quaterniond> r(nn, Eigen::Quaterniond::Identity());
    for (std::size_t i = 0; i < nn; ++i) {
        const tinygltf::Node& n = m.nodes[i];
        REQUIRE(n.matrix.empty());
        if (n.translation.size() == 3) t[i] = {n.translation[0], n.translation[1], n.translation[2]};
        if (n.rotation.size() == 4) r[i] = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
        if (n.scale.size() == 3) s[i] = {n.scale[0], n.scale[1], n.scale[2]};
    }
    for (const tinygltf::AnimationChannel& ch : m.animations.at(0).channels) {
        const tinygltf::AnimationSampler& smp = m.animations[0].samplers.at(static_cast<std::size_t>(ch.sampler));
        int nc = 0;
        const std::vector<float> v = read_floats(m, smp.output, nc);
        const std::size_t i = static_cast<std::size_t>(ch.target_node);
        REQUIRE((k + 1) * std::size_t(nc) <= v.size());
        const float* p = &v[k * std::size_t(nc)];
        if (ch.target_path == "translation") t[i] = Eigen::Vector3d(p[0], p[1], p[2]);
        if (ch.target_path == "rotation") r[i] = Eigen::Quaterniond(p[3], p[0], p[1], p[2]).normalized();
        if (ch.target_path == "scale") s[i] = Eigen::Vector3d(p[0], p[1], p[2]);
    }
    std::vector<Eigen::Vector3d> world(nn, Eigen::Vector3d::Constant(std::nan("")));
    std::function<void(int, const Eigen::Affine3d&)> visit = [&](int node, const Eigen::Affine3d& parent) {
        const std::size_t i = static_cast<std::size_t>(node);
        Eigen::Affine3d local = Eigen::Affine3d::Identity();
        local.translate(t[i]).rotate(r[i]).scale(s[i]);
        const Eigen::Affine3d w = parent * local;
        world[i] = w.translation();
        for (int c : m.nodes[i].children) visit(c, w);
    };
    for (int root : m.scenes.at(0).nodes) visit(root, Eigen::Affine3d::Identity());
    return world;
}

/// Runs the Khronos glTF-Validator on `file` when node and the validator are
/// installed: checks zero errors and zero warnings.  Returns false (with a
/// MESSAGE) when it had to skip.
inline bool run_gltf_validator(const std::filesystem::path& file) {
    const std::filesystem::path dir = source_dir() / "tests" / "gltf-validator";
    if (std::system("command -v node > /dev/null 2>&1") != 0 ||
        !std::filesystem::exists(dir / "node_modules" / "gltf-validator" / "package.json")) {
        MESSAGE("glTF-Validator not installed, not validating " << file.filename().string()
                << " (install: cd tests/gltf-validator && npm ci)");
        return false;
    }
    const std::filesystem::path report = file.string() + ".report.json", summary = file.string() + ".summary.txt";
    const std::string cmd = "node '" + (dir / "validate.mjs").string() + "' '" + file.string() + "' > '" +
                            report.string() + "' 2> '" + summary.string() + "'";
    const int rc = std::system(cmd.c_str());
    const std::string text = read_text(report), summary_text = read_text(summary);
    const std::string line = summary_text.substr(0, summary_text.find('\n'));
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    std::string codes;
    if (!j.is_discarded())
        for (const auto& m : j["issues"]["messages"]) codes += " " + m["code"].get<std::string>();
    const std::string note = "glTF-Validator: " + line + (codes.empty() ? std::string() : "; codes:" + codes);
    MESSAGE(note);
    {
        INFO(summary_text);
        INFO(text.substr(0, 4000));
        CHECK(rc == 0);
        REQUIRE(!j.is_discarded());
        CHECK(j["issues"]["numErrors"] == 0);
        CHECK(j["issues"]["numWarnings"] == 0);
    }
    std::filesystem::remove(report);
    std::filesystem::remove(summary);
    return true;
}

} // namespace silo::test
