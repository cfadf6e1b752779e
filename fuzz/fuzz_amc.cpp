// fuzz_amc - libFuzzer harness for the AMC (Acclaim motion) reader.
//
// Every input is parsed as AMC against one fixed skeleton, CMU subject 02's
// ASF (amc_skeleton.inc), with tight limits (1e4 frames, 1e5 values, 64 KiB
// lines).  Whatever parses must be a consistent motion (parents first,
// channel ranges, finite values), and must survive write_bvh/read_bvh: the
// BVH must parse, with the same joints, frame count and world positions (the
// writer folds each bone's axis into Z Y X channels, so this checks that
// folding on fuzzed angles).  A violated property aborts.
//
// Build: see fuzz_bvh.cpp; seed corpus fuzz/corpus/amc/ (CMU trials of
// subjects with the same bone names).
#include "fuzz_common.hpp"

#include "silo/io/asf_amc.hpp"

#include <cstddef>
#include <cstdint>
#include <span>

namespace {

const silo::io::asf_skeleton& skeleton() {
    static const silo::io::asf_skeleton s = [] {
        static constexpr char text[] =
#include "amc_skeleton.inc"
            ;
        silo::io::asf_skeleton out;
        const silo::io::parse_result r = silo::io::read_asf(std::span<const char>(text, sizeof text - 1), out, {}, "02.asf");
        if (!r) {
            std::fprintf(stderr, "fuzz_amc: the built-in skeleton does not parse: %s\n", r.description().c_str());
            std::abort();
        }
        return out;
    }();
    return s;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    silo::io::amc_options limits;
    limits.max_frames = 10'000;
    limits.max_values = 100'000;
    limits.max_line_length = 64 * 1024;

    silo::io::motion m;
    const std::span<const char> text(reinterpret_cast<const char*>(data), size);
    if (!silo::io::read_amc(text, skeleton(), m, limits, "<fuzz>")) return 0;
    silo::fuzz::require_consistent(m);

    silo::io::bvh_options bvh_limits;
    bvh_limits.max_joints = 256;
    bvh_limits.max_values = 2 * limits.max_values;
    const silo::io::motion again = silo::fuzz::write_and_reread_bvh(m, bvh_limits);
    if (again.joints.size() != m.joints.size()) silo::fuzz::fail("joint count after write_bvh", again.joints.size());
    for (std::size_t j = 0; j < m.joints.size(); ++j)
        if (again.joints[j].name != m.joints[j].name || again.joints[j].parent != m.joints[j].parent)
            silo::fuzz::fail("joint name/parent after write_bvh", j);
    if (again.frame_count != m.frame_count) silo::fuzz::fail("frame count after write_bvh", again.frame_count);
    silo::fuzz::require_same_positions(m, again);
    return 0;
}
