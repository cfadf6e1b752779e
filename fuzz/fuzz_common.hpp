// fuzz_common.hpp - helpers shared by the fuzz harnesses (not part of silo).
//
// A harness is one `LLVMFuzzerTestOneInput` that must never crash on input it
// rejects, and that abort()s (through silo::fuzz::fail) when a property it
// checks does not hold: libFuzzer then reports a crash and keeps the input,
// and replay_main.cpp fails the corpus test.  same_motion() is the round-trip
// property of every mocap reader: parse, write, parse again, compare.
#pragma once

#include "silo/io/motion.hpp"

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace silo::fuzz {

[[noreturn]] inline void fail(std::string_view what, std::size_t index = 0) {
    std::fprintf(stderr, "fuzz property violated: %.*s (index %zu)\n", static_cast<int>(what.size()), what.data(),
                 index);
    std::fflush(stderr);
    std::abort();
}

/// Equal within `rel` relative (tiny absolute slack for subnormals).
inline bool close(double a, double b, double rel = 1e-6) noexcept {
    if (a == b) return true;
    const double d = std::fabs(a - b);
    return d <= rel * std::fmax(std::fabs(a), std::fabs(b)) || d < 1e-300;
}

/// The root translation a reader's rule makes of the root OFFSET (the writer
/// may write an ignored OFFSET as zeros, so the raw OFFSETs can differ).
inline Eigen::Vector3d effective_offset(const io::motion& m, std::size_t j) {
    const io::joint& jt = m.joints[j];
    if (jt.parent >= 0 || m.root_rule == io::root_offset_rule::add) return jt.offset;
    for (io::channel_type c : jt.channels)
        if (!io::is_rotation(c)) return Eigen::Vector3d::Zero();
    return jt.offset;
}

/// Abort unless `b` (written and parsed again) describes the same motion as `a`:
/// joints (names, parents, end sites, channels, offsets), frame count, frame
/// time and every value within 1e-6 relative.
inline void require_same_motion(const io::motion& a, const io::motion& b) {
    if (a.joints.size() != b.joints.size()) fail("joint count", b.joints.size());
    for (std::size_t j = 0; j < a.joints.size(); ++j) {
        const io::joint& x = a.joints[j];
        const io::joint& y = b.joints[j];
        if (x.name != y.name) fail("joint name", j);
        if (x.parent != y.parent) fail("joint parent", j);
        if (x.end_site != y.end_site) fail("end site flag", j);
        if (x.channels != y.channels) fail("joint channels", j);
        if (x.first_channel != y.first_channel) fail("first channel", j);
        const Eigen::Vector3d ox = effective_offset(a, j), oy = effective_offset(b, j);
        for (int i = 0; i < 3; ++i)
            if (!close(ox[i], oy[i])) fail("joint offset", j);
    }
    if (a.channel_count != b.channel_count) fail("channel count", b.channel_count);
    if (a.frame_count != b.frame_count) fail("frame count", b.frame_count);
    if (!close(a.frame_time, b.frame_time)) fail("frame time");
    if (a.values.size() != b.values.size()) fail("value count", b.values.size());
    for (std::size_t i = 0; i < a.values.size(); ++i)
        if (!close(a.values[i], b.values[i])) fail("frame value", i);
}

} // namespace silo::fuzz
