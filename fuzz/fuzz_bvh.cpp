// fuzz_bvh - libFuzzer harness for the BVH reader and writer.
//
// Parses the input from memory with tight limits (256 joints, 1e5 values,
// 64 KiB lines), so no input can make the harness allocate more than a few MB.
// Inputs that fail to parse are fine (the reader must only say why).  Inputs
// that parse are written back with write_bvh and parsed again, and the two
// motions must agree (silo::fuzz::require_same_motion) or the harness aborts.
//
// Build: -DSILO_FUZZ_ENGINE=libfuzzer (clang, -fsanitize=fuzzer,address,undefined)
// makes it a fuzzer; the default links fuzz/replay_main.cpp and runs the seed
// corpus fuzz/corpus/bvh/ as a test.  See scripts/test.sh --fuzz.
#include "fuzz_common.hpp"

#include "silo/io/bvh.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    silo::io::bvh_options limits;
    limits.max_joints = 256;
    limits.max_channels = 6 * 256;
    limits.max_frames = 100'000;
    limits.max_values = 100'000;
    limits.max_line_length = 64 * 1024;
    limits.max_depth = 256;

    silo::io::motion first;
    const std::span<const char> text(reinterpret_cast<const char*>(data), size);
    if (!silo::io::read_bvh(text, first, limits, "<fuzz>")) return 0;

    const std::string written = silo::io::write_bvh(first);
    // The writer indents by depth and prints every number with up to 9 digits,
    // so its lines may be longer than the input's: relax only that limit.
    silo::io::bvh_options relaxed = limits;
    relaxed.max_line_length = 1 << 20;
    silo::io::motion second;
    const silo::io::parse_result r =
        silo::io::read_bvh(std::span<const char>(written.data(), written.size()), second, relaxed, "<written>");
    if (!r) {
        std::fprintf(stderr, "write_bvh output does not parse: %s\n", r.description().c_str());
        silo::fuzz::fail("re-parse of write_bvh output");
    }
    silo::fuzz::require_same_motion(first, second);
    return 0;
}
