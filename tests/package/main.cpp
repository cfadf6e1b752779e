// tests/package/main.cpp - the one program every packaging consumer builds
// (cmake/, pkgconfig/, meson/): it sees silo only as an outside project does,
// through the installed headers and library (or the Meson subproject).
//
// What: one core call (describe_silhouette on a drawn rectangle) and one
//   silo::io call (read_bvh + joint_positions on a two-joint BVH in memory),
//   each checked against values worked out by hand from the geometry, so a
//   broken package (wrong headers, missing library, ABI mismatch) fails.
//   Built with SILO_PACKAGE_CORE_ONLY, only the core check: that build uses
//   the core package alone (silo::core, silo.pc, dependency('silo')), which
//   must work without the formats library.
// Input -> output: none -> exit 0 and "package consumer (...): ok", or exit 1
//   and each check that failed.
// Memory: stack buffers and the library's own allocations (formats).
// Errors: every failed check is printed; the exit status is 1 if any failed.
#include "silo/features/silhouette_descriptor.hpp"
#if !defined(SILO_PACKAGE_CORE_ONLY)
#include "silo/io/bvh.hpp"
#include "silo/io/motion.hpp"
#endif

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string_view>

namespace {

int failures = 0;

void check(bool ok, const char* what) {
    if (!ok) {
        std::printf("FAILED: %s\n", what);
        ++failures;
    }
}

constexpr int W = 12, H = 20;

// Fill [x0, x1] x [y0, y1] (inclusive pixel indices) of a W x H mask.
void draw_box(std::uint8_t (&mask)[W * H], int x0, int x1, int y0, int y1) {
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) mask[y * W + x] = (x >= x0 && x <= x1 && y >= y0 && y <= y1) ? 255 : 0;
}

void core_check() {
    alignas(8) static std::byte workspace[silo::describe_workspace_bytes(W, H)];
    std::uint8_t mask[W * H];
    // Pixels x 2..9, y 3..16: the box spans [2, 10) x [3, 17) in continuous
    // coordinates, so its centre is (6, 10) and its height 14 pixels.
    draw_box(mask, 2, 9, 3, 16);
    silo::silhouette_descriptor tall{};
    silo::silhouette_frame frame{};
    const auto st = silo::describe_silhouette(silo::mask_view(mask, W, H), workspace, tall, frame);
    check(st == silo::describe_status::ok, "describe_silhouette returns ok for a rectangle");
    check(std::fabs(frame.centre_x - 6.0) < 1e-6 && std::fabs(frame.centre_y - 10.0) < 1e-6,
          "rectangle centre is (6, 10)");
    check(std::fabs(frame.height - 14.0) < 1e-6, "rectangle height is 14");
    // A different shape (a wide, flat box) must give a different turning trace.
    draw_box(mask, 0, 11, 8, 10);
    silo::silhouette_descriptor flat{};
    check(silo::describe_silhouette(silo::mask_view(mask, W, H), workspace, flat, frame) == silo::describe_status::ok,
          "describe_silhouette returns ok for a flat box");
    check(silo::turning_distance_q(tall.turning, tall.turning) == 0.0f, "turning distance to itself is 0");
    check(silo::turning_distance_q(tall.turning, flat.turning) > 0.0f, "a tall and a flat box differ");
    // All foreground pixels gone: reported, not a crash.
    draw_box(mask, 1, 0, 1, 0);
    check(silo::describe_silhouette(silo::mask_view(mask, W, H), workspace, flat, frame) ==
              silo::describe_status::empty,
          "an empty mask is reported as empty");
}

#if !defined(SILO_PACKAGE_CORE_ONLY)
void formats_check() {
    // Root at (1, 2, 3) turned 90 degrees about Z; the chest sits 10 units up
    // the root's y axis, which the turn maps to -x: world (1 - 10, 2, 3).
    constexpr std::string_view bvh = "HIERARCHY\n"
                                     "ROOT Hips\n{\n  OFFSET 0 0 0\n"
                                     "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                                     "  JOINT Chest\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
                                     "    End Site\n    {\n      OFFSET 0 5 0\n    }\n  }\n}\n"
                                     "MOTION\nFrames: 1\nFrame Time: 0.04\n"
                                     "1 2 3 90 0 0 0 0 0\n";
    silo::io::motion m;
    const silo::io::parse_result r = silo::io::read_bvh(std::span<const char>(bvh.data(), bvh.size()), m);
    check(r.ok(), "read_bvh parses a two-joint BVH");
    if (!r.ok()) {
        std::printf("  %s\n", r.description().c_str());
        return;
    }
    check(m.frame_count == 1 && m.channel_count == 9, "one frame of nine channels");
    const int chest = m.find_joint("Chest");
    check(chest > 0, "the Chest joint is found");
    if (chest <= 0) return;
    const auto p = silo::io::joint_positions(m, 0);
    const Eigen::Vector3d want(-9.0, 2.0, 3.0);
    check((p[static_cast<std::size_t>(chest)] - want).norm() < 1e-9, "Chest is at (-9, 2, 3)");
    // And malformed input is an error with a position, not a crash.
    constexpr std::string_view bad = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 zero 0\n";
    silo::io::motion m2;
    const auto r2 = silo::io::read_bvh(std::span<const char>(bad.data(), bad.size()), m2);
    check(!r2.ok() && r2.line == 4, "a bad number is reported on line 4");
}
#endif

} // namespace

int main() {
#if defined(SILO_PACKAGE_CORE_ONLY)
    const char* name = "package consumer (core only)";
#else
    const char* name = "package consumer (core + formats)";
#endif
    core_check();
#if !defined(SILO_PACKAGE_CORE_ONLY)
    formats_check();
#endif
    if (failures) {
        std::printf("%s: %d check(s) failed\n", name, failures);
        return 1;
    }
    std::printf("%s: ok\n", name);
    return 0;
}
