// fuzz_asf - libFuzzer harness for the ASF (Acclaim skeleton) reader.
//
// Parses the input from memory with tight limits (256 bones, 64 KiB lines).
// Whatever parses must be a well-formed skeleton: parent and child indices in
// range and agreeing with each other, no cycles (every bone reachable from
// the root once), at most 7 distinct dofs, limits absent or one per dof,
// unique names, finite numbers and an orthonormal axis.  The skeleton must
// then work as the base of a motion: an AMC with no frames must fail cleanly,
// and, when every bone name is a plain word, a one-frame AMC of zeros written
// for it must parse and survive write_bvh/read_bvh with the same world
// positions.  A violated property aborts (libFuzzer keeps the input).
//
// Build: see fuzz_bvh.cpp; seed corpus fuzz/corpus/asf/.
#include "fuzz_common.hpp"

#include "silo/io/asf_amc.hpp"

#include <cctype>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace {

bool plain_word(const std::string& s) {
    if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0])) || s[0] == ':' || s[0] == '#') return false;
    for (char c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
    return true;
}

void require_well_formed(const silo::io::asf_skeleton& s) {
    using silo::fuzz::fail;
    const std::size_t n = s.bones.size();
    if (!(s.length > 0) || !std::isfinite(s.length)) fail("units length");
    std::vector<int> reached(n, 0);
    std::vector<int> stack;
    for (int c : s.root.children) {
        if (c < 0 || static_cast<std::size_t>(c) >= n) fail("root child index");
        if (s.bones[static_cast<std::size_t>(c)].parent != -1) fail("root child's parent", static_cast<std::size_t>(c));
        stack.push_back(c);
    }
    while (!stack.empty()) {
        const auto b = static_cast<std::size_t>(stack.back());
        stack.pop_back();
        if (reached[b]++) fail("bone reached twice (cycle or two parents)", b);
        for (int c : s.bones[b].children) {
            if (c < 0 || static_cast<std::size_t>(c) >= n) fail("child index", b);
            if (s.bones[static_cast<std::size_t>(c)].parent != static_cast<int>(b)) fail("child's parent", b);
            stack.push_back(c);
        }
    }
    for (std::size_t b = 0; b < n; ++b) {
        const silo::io::asf_bone& bone = s.bones[b];
        if (!reached[b]) fail("bone not reachable from the root", b);
        if (bone.parent < -1 || bone.parent >= static_cast<int>(n)) fail("parent index", b);
        if (s.find_bone(bone.name) != static_cast<int>(b)) fail("bone name not unique / not found", b);
        if (bone.dofs.size() > 7) fail("more than 7 dofs", b);
        for (std::size_t i = 0; i < bone.dofs.size(); ++i)
            for (std::size_t k = i + 1; k < bone.dofs.size(); ++k)
                if (bone.dofs[i] == bone.dofs[k]) fail("repeated dof", b);
        if (!bone.limits.empty() && bone.limits.size() != bone.dofs.size()) fail("limits count", b);
        if (!bone.direction.allFinite() || !std::isfinite(bone.length) || bone.length < 0) fail("direction/length", b);
        const Eigen::Matrix3d c = bone.axis;
        if (!c.allFinite() || !(c.transpose() * c).isIdentity(1e-9) || std::fabs(c.determinant() - 1) > 1e-9)
            fail("axis is not a rotation", b);
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    silo::io::asf_options limits;
    limits.max_bones = 256;
    limits.max_line_length = 64 * 1024;

    silo::io::asf_skeleton skel;
    const std::span<const char> text(reinterpret_cast<const char*>(data), size);
    if (!silo::io::read_asf(text, skel, limits, "<fuzz>")) return 0;
    require_well_formed(skel);

    silo::io::amc_options amc_limits;
    amc_limits.max_frames = 16;
    amc_limits.max_values = 100'000;
    amc_limits.max_line_length = 64 * 1024;
    silo::io::motion m;
    if (silo::io::read_amc(std::span<const char>(), skel, m, amc_limits, "<empty>").ok()) {
        // An AMC without frames may be accepted; then it must be a motion with none.
        if (m.frame_count != 0) silo::fuzz::fail("empty AMC gave frames");
    }

    // One frame of zeros, written for this skeleton.
    std::string amc = ":FULLY-SPECIFIED\n:DEGREES\n1\n";
    auto zeros = [&](const std::string& name, std::size_t count) {
        amc += name;
        for (std::size_t i = 0; i < count; ++i) amc += " 0";
        amc += '\n';
    };
    zeros("root", skel.root.order.size());
    for (const silo::io::asf_bone& b : skel.bones) {
        if (!plain_word(b.name) || b.name == "root") return 0;
        if (!b.dofs.empty()) zeros(b.name, b.dofs.size());
    }
    const silo::io::parse_result r =
        silo::io::read_amc(std::span<const char>(amc.data(), amc.size()), skel, m, amc_limits, "<zeros>");
    if (!r) {
        std::fprintf(stderr, "a one-frame AMC of zeros does not parse: %s\n%s", r.description().c_str(), amc.c_str());
        silo::fuzz::fail("AMC of zeros for an accepted skeleton");
    }
    if (m.frame_count != 1) silo::fuzz::fail("AMC of zeros: frame count", m.frame_count);
    silo::fuzz::require_consistent(m);

    silo::io::bvh_options bvh_limits;
    bvh_limits.max_joints = 2 * 256 + 1;
    bvh_limits.max_channels = 6 * (2 * 256 + 1);
    bvh_limits.max_depth = 2 * 256 + 1;
    const silo::io::motion again = silo::fuzz::write_and_reread_bvh(m, bvh_limits);
    silo::fuzz::require_same_positions(m, again);
    return 0;
}
