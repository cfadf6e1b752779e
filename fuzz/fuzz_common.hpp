// fuzz_common.hpp - helpers shared by the fuzz harnesses (not part of silo).
//
// A harness is one `LLVMFuzzerTestOneInput` that must never crash on input it
// rejects, and that abort()s (through silo::fuzz::fail) when a property it
// checks does not hold: libFuzzer then reports a crash and keeps the input,
// and replay_main.cpp fails the corpus test.  same_motion() is the round-trip
// property of every mocap reader: parse, write, parse again, compare.
#pragma once

#include "silo/io/bvh.hpp"
#include "silo/io/motion.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <string_view>
#include <vector>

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

/// Abort unless the motion is internally consistent: parents before children,
/// channel ranges inside a frame row, values and offsets finite.
inline void require_consistent(const io::motion& m) {
    std::size_t channels = 0;
    for (std::size_t j = 0; j < m.joints.size(); ++j) {
        const io::joint& jt = m.joints[j];
        if (jt.parent >= static_cast<int>(j) || jt.parent < -1) fail("parent index", j);
        if (jt.first_channel != static_cast<int>(channels)) fail("first channel", j);
        if (jt.end_site && !jt.channels.empty()) fail("end site with channels", j);
        if (!jt.limits.empty() && jt.limits.size() != jt.channels.size()) fail("limits size", j);
        if (!jt.offset.allFinite() || !jt.axis.allFinite()) fail("offset or axis not finite", j);
        channels += jt.channels.size();
    }
    if (channels != m.channel_count) fail("channel count", channels);
    if (m.values.size() != m.frame_count * m.channel_count) fail("values size", m.values.size());
    for (std::size_t i = 0; i < m.values.size(); ++i)
        if (!std::isfinite(m.values[i])) fail("value not finite", i);
    if (!(m.frame_time > 0) || !std::isfinite(m.frame_time)) fail("frame time");
}

/// write_bvh(m), parsed again with read_bvh (line limit relaxed: the writer's
/// lines can be longer than the input's).  Aborts if the output does not parse.
inline io::motion write_and_reread_bvh(const io::motion& m, io::bvh_options limits) {
    const std::string written = io::write_bvh(m);
    limits.max_line_length = 1 << 20;
    io::motion again;
    const io::parse_result r =
        io::read_bvh(std::span<const char>(written.data(), written.size()), again, limits, "<written>");
    if (!r) {
        std::fprintf(stderr, "write_bvh output does not parse: %s\n", r.description().c_str());
        fail("re-parse of write_bvh output");
    }
    return again;
}

/// Abort unless every joint of `a` and `b` (same skeleton shape) is at the same
/// world position in every frame, within 1e-6 of the motion's scale.  Frames
/// with a value over `max_value` in magnitude are skipped: the writer's 9
/// significant digits cannot keep huge angles exact.
inline void require_same_positions(const io::motion& a, const io::motion& b, double max_value = 1e4) {
    if (a.joints.size() != b.joints.size() || a.frame_count != b.frame_count) fail("positions: shape");
    std::vector<Eigen::Isometry3d> wa(a.joints.size()), wb(b.joints.size());
    double length = 0;
    for (const io::joint& j : a.joints) length += j.offset.norm();
    for (std::size_t f = 0; f < a.frame_count; ++f) {
        const auto row = a.frame(f);
        if (std::any_of(row.begin(), row.end(), [&](double v) { return std::fabs(v) > max_value; })) continue;
        io::forward_kinematics(a, f, wa);
        io::forward_kinematics(b, f, wb);
        double scale = 1 + length;
        for (const auto& t : wa) scale = std::max(scale, t.translation().norm());
        for (std::size_t j = 0; j < a.joints.size(); ++j)
            if ((wa[j].translation() - wb[j].translation()).norm() > 1e-6 * scale) {
                std::fprintf(stderr, "frame %zu joint %s: |%g %g %g| vs |%g %g %g| (scale %g)\n", f,
                             a.joints[j].name.c_str(), wa[j].translation().x(), wa[j].translation().y(),
                             wa[j].translation().z(), wb[j].translation().x(), wb[j].translation().y(),
                             wb[j].translation().z(), scale);
                fail("world position after write_bvh/read_bvh", j);
            }
    }
}

} // namespace silo::fuzz
