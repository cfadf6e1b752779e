// The quick start's track, byte for byte: what silo-track writes for the bundled held-out walk
// equals the files recorded before the batch pipeline moved into pipeline/ (issue 20: outputs
// unchanged).  tests/data/quickstart-track/README.md says how they were made and when to record
// them again.  The same for a CASIA-B clip from video, as checksums (tests/data/casia-track/).
#include "support.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {
std::string tool(const char* name) { return "'" + (silo::test::tools_dir() / name).string() + "' "; }
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// The first line where two texts differ, for the message.
std::string first_difference(const std::string& a, const std::string& b) {
    std::size_t i = 0, line = 1;
    while (i < a.size() && i < b.size() && a[i] == b[i]) line += a[i++] == '\n';
    const std::size_t sa = a.rfind('\n', i == 0 ? 0 : i - 1), sb = b.rfind('\n', i == 0 ? 0 : i - 1);
    const std::size_t ba = sa == std::string::npos ? 0 : sa + 1, bb = sb == std::string::npos ? 0 : sb + 1;
    return "line " + std::to_string(line) + ":\n  recorded: " + a.substr(ba, a.find('\n', ba) - ba).substr(0, 200) +
           "\n  now:      " + b.substr(bb, b.find('\n', bb) - bb).substr(0, 200);
}
} // namespace

TEST_CASE("quick start: silo-track's poses.csv, points20.json, track.bvh and trajectory.csv equal the recorded ones") {
    const fs::path src = silo::test::source_dir(), dir = silo::test::fresh_temp_dir("quickstart-outputs");
    const fs::path& lib = silo::test::default_library();
    const fs::path walk = dir / "walk-16_15", out = dir / "track";
    auto r = silo::test::run_command(tool("silo-render") + q(src / "data/eval/mocap/asf-amc/16/16_15.amc") +
                                " --frames 100 --size 480x240 --quiet -o " + q(walk));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command(tool("silo-track") + q(walk) + " -l " + q(lib) + " -o " + q(out) + " --landmarks model --quiet");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    for (const std::string f : {"poses.csv", "points20.json", "track.bvh", "trajectory.csv"}) {
        CAPTURE(f);
        const std::string recorded = silo::test::read_text(silo::test::data_dir() / "quickstart-track" / f);
        const std::string now = silo::test::read_text(out / f);
        REQUIRE(!recorded.empty());
#if !defined(__x86_64__)
        // The files were recorded on x86-64.  The BVH's joint angles go through libm (Euler
        // angles from rotations): on aarch64, 3 of its values differ in the tenth digit, while
        // poses.csv, points20.json and trajectory.csv are the same bytes (measured under qemu).
        if (f == "track.bvh") {
            MESSAGE("track.bvh not compared byte for byte off x86-64 (recorded there)");
            continue;
        }
#endif
        CHECK_MESSAGE(recorded == now, first_difference(recorded, now));
    }
}

TEST_CASE("CASIA-B: silo-track's poses.csv, points20.json, track.bvh and trajectory.csv have the recorded checksums") {
    // The batch pipeline on real video (segmentation against a plate, then the track), as before
    // the move into pipeline/: tests/data/casia-track/README.md.
    std::string skip;
    const fs::path casia = silo::test::casia_b_dir(skip);
    if (casia.empty()) {
        MESSAGE(skip);
        return;
    }
    const fs::path dir = silo::test::fresh_temp_dir("casia-outputs"), out = dir / "track";
    const fs::path& lib = silo::test::default_library();
    auto r = silo::test::run_command(tool("silo-track") + q(casia / "001-nm-01-090.avi") + " --background plate:" +
                                q(casia / "001-bkgrd-090.avi") + " -l " + q(lib) + " -o " + q(out) + " --quiet --no-overlays");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command("cd " + q(out) + " && sha256sum poses.csv points20.json track.bvh trajectory.csv");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const std::string recorded = silo::test::read_text(silo::test::data_dir() / "casia-track" / "sha256.txt");
    REQUIRE(!recorded.empty());
    std::istringstream want(recorded), got(r.output);
    std::string a, b;
    std::size_t lines = 0;
    while (std::getline(want, a) && std::getline(got, b)) {
        ++lines;
#if !defined(__x86_64__)
        if (a.find("track.bvh") != std::string::npos) continue; // recorded on x86-64 (libm's Euler angles)
#endif
        CHECK(a == b);
    }
    CHECK(lines == 4);
}
