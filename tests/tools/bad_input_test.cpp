// Bad input for every tool, run as a user runs it (issue 7, item 5).
//
// Each row of the tables below gives a tool a broken file - empty, cut short,
// the wrong type, or declaring a huge size or count - made in a temp folder
// by this test.  The tool must exit 1 with a message that names the file,
// leave no output behind, and neither crash nor hang nor allocate what the
// header declares: every command runs under `timeout` and (except in
// sanitizer builds, whose shadow memory needs the address space) under
// `ulimit -v` of 1.5 GB.  The segmentation cases with a documented degraded
// result (nobody in the frames: empty masks; two people: the larger one;
// an all-foreground frame: that frame's mask, the others empty) check the
// masks themselves.
#include "support.hpp"

#include "silo/io/image_io.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using silo::test::sanitized;

bool have_tools() {
    for (const char* t : {"silo-mocap", "silo-pack", "silo-render", "silo-segment", "silo-gltf"})
        if (!fs::exists(silo::test::tools_dir() / t)) return false;
    return true;
}

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

/// Run `tool args` in `dir` with a time limit and (unsanitized) an address-space limit.
silo::test::run_result run_tool(const fs::path& dir, const std::string& tool, const std::string& args) {
    std::string cmd = "cd " + quote(dir) + " && ";
    if (!sanitized) cmd += "ulimit -v 1500000 && ";
    cmd += "timeout 30 " + quote(silo::test::tools_dir() / tool) + " " + args;
    return silo::test::run_command(cmd);
}

void write_file(const fs::path& p, const std::string& bytes) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << bytes;
}

std::string png_bytes(int w, int h, int channels, const std::vector<std::uint8_t>& px) {
    std::string out;
    REQUIRE(silo::io::encode_png(px.data(), w, h, channels, std::ptrdiff_t(w) * channels, out));
    return out;
}

/// The bundled BVH with its 'Frames:' count replaced and only its first `keep` frame lines.
std::string bvh_with_frames(const std::string& declared, int keep) {
    const std::string s = silo::test::read_text(silo::test::source_dir() / "data/mocap/bvh/cgspeed-mb/02_01.bvh");
    const std::size_t f = s.find("Frames:");
    const std::size_t f_end = s.find('\n', f);
    const std::size_t t = s.find("Frame Time:");
    std::size_t end = s.find('\n', t) + 1;
    for (int k = 0; k < keep; ++k) end = s.find('\n', end) + 1;
    return s.substr(0, f) + "Frames: " + declared + s.substr(f_end, end - f_end);
}

/// The bad files, made once per test case in a fresh folder.
fs::path make_bad_files(const char* name) {
    const fs::path d = silo::test::fresh_temp_dir(std::string("bad-input-") + name);
    const fs::path src = silo::test::source_dir();
    const std::string bvh = silo::test::read_text(src / "data/mocap/bvh/cgspeed-mb/02_01.bvh");
    const std::string amc = silo::test::read_text(src / "data/mocap/asf-amc/02/02_01.amc");
    const std::string asf = silo::test::read_text(src / "data/mocap/asf-amc/02/02.asf");
    const std::string png = png_bytes(4, 3, 3, std::vector<std::uint8_t>(36, 200));
    const std::string silo = silo::test::read_text(src / "fuzz/corpus/silo/walk_02_01_2az.silo");
    REQUIRE(bvh.size() > 10000);
    REQUIRE(silo.size() > 1000);

    write_file(d / "empty.bvh", "");
    write_file(d / "cut.bvh", bvh.substr(0, 3000));                     // inside the hierarchy
    write_file(d / "cut_motion.bvh", bvh.substr(0, bvh.size() / 2));     // inside a frame line
    write_file(d / "png.bvh", png);                                      // a PNG named .bvh
    write_file(d / "frames_2e9.bvh", bvh_with_frames("2000000000", 2));  // over the reader's limit
    write_file(d / "frames_2e6.bvh", bvh_with_frames("2000000", 2));     // under it: 1.5 GB if trusted
    write_file(d / "frames_0.bvh", bvh_with_frames("0", 0));
    write_file(d / "subj/02.asf", asf);
    write_file(d / "subj/02_empty.amc", "");
    write_file(d / "subj/02_cut.amc", amc.substr(0, 2000));
    write_file(d / "subj/02_png.amc", png);
    write_file(d / "noasf/02_01.amc", amc.substr(0, 20000));
    write_file(d / "bvh.silo", bvh.substr(0, 20000));                    // a BVH named .silo
    write_file(d / "png.silo", png);
    write_file(d / "empty.silo", "");
    write_file(d / "cut.silo", silo.substr(0, silo.size() / 2));
    write_file(d / "huge_counts.silo", silo::test::read_text(src / "fuzz/corpus/silo/invalid_library_huge_counts.silo"));
    fs::create_directories(d / "no_mocap");
    write_file(d / "no_mocap/readme.txt", "nothing here\n");

    // Frames for silo-segment.
    fs::create_directories(d / "empty_dir");
    write_file(d / "not_images/notes.txt", "not a frame\n");
    write_file(d / "huge_pgm/f001.pgm", "P5\n100000 100000\n255\n");
    write_file(d / "cut_pgm/f001.pgm", "P5\n4000 4000\n255\nabc");
    write_file(d / "cut_png/f001.png", png.substr(0, png.size() / 2));
    write_file(d / "bvh_png/f001.png", bvh.substr(0, 4000));
    write_file(d / "mixed_sizes/f001.png", png);
    write_file(d / "mixed_sizes/f002.png", png_bytes(5, 3, 3, std::vector<std::uint8_t>(45, 200)));
    write_file(d / "empty.y4m", "");
    write_file(d / "huge.y4m", "YUV4MPEG2 W16384 H16384 C444\nFRAME\nabc");
    write_file(d / "big_cut.y4m", "YUV4MPEG2 W4000 H4000 C444\nFRAME\nabc");
    write_file(d / "cut.y4m", "YUV4MPEG2 W8 H8 C444\nFRAME\n" + std::string(100, '\x80'));
    write_file(d / "png.y4m", png);
    return d;
}

struct bad_case {
    const char* tool;
    std::string args; ///< run in the temp folder
    std::string file; ///< the file (or folder) the message must name
};

void check_rejected(const fs::path& dir, const bad_case& c) {
    const auto r = run_tool(dir, c.tool, c.args);
    const std::string what = std::string(c.tool) + " " + c.args + "\n" + r.output;
    INFO(what);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find(c.file) != std::string::npos);
    CHECK(r.output.find(std::string(c.tool) + ": error: ") != std::string::npos);
    for (const char* bad : {"Sanitizer", "terminate called", "bad_alloc", "Segmentation", "Aborted", "core dumped"})
        CHECK(r.output.find(bad) == std::string::npos);
    // Nothing half-written is left behind.
    for (const char* out : {"out.json", "out.csv", "out.silo", "out.glb", "out.gltf", "report.md"})
        CHECK_FALSE(fs::exists(dir / out));
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
        CHECK_MESSAGE(e.path().filename().string().find(".tmp-") == std::string::npos, e.path().string());
}

/// Masks written by silo-segment: foreground pixel count per mask, in file order.
std::vector<std::size_t> mask_areas(const fs::path& folder, std::vector<silo::io::image8>* masks = nullptr) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(folder)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    std::vector<std::size_t> areas;
    for (const auto& f : files) {
        silo::io::image8 m;
        silo::io::image_read_options o;
        o.channels = 1;
        REQUIRE_MESSAGE(silo::io::read_image(f.string(), m, o).ok(), f.string());
        std::size_t n = 0;
        for (std::uint8_t v : m.pixels) n += v != 0;
        areas.push_back(n);
        if (masks) masks->push_back(std::move(m));
    }
    return areas;
}

constexpr int fw = 64, fh = 48;

/// A grey 64 x 48 frame with optional rectangles (x0, y0, x1, y1, value).
struct rect {
    int x0, y0, x1, y1;
    std::uint8_t v;
};
std::string frame_png(std::initializer_list<rect> rects, std::uint8_t ground = 100) {
    std::vector<std::uint8_t> px(std::size_t(fw) * fh * 3, ground);
    for (const rect& r : rects)
        for (int y = r.y0; y < r.y1; ++y)
            for (int x = r.x0; x < r.x1; ++x)
                for (int c = 0; c < 3; ++c) px[(std::size_t(y) * fw + x) * 3 + c] = r.v;
    return png_bytes(fw, fh, 3, px);
}

} // namespace

TEST_CASE("bad input: mocap tools refuse broken motion files, naming them") {
    if (!have_tools()) {
        MESSAGE("tools not built (SILO_BUILD_TOOLS=OFF): skipping");
        return;
    }
    const fs::path dir = make_bad_files("mocap");
    const char* files[] = {"empty.bvh",         "cut.bvh",           "cut_motion.bvh",   "png.bvh",
                           "frames_2e9.bvh",    "frames_2e6.bvh",    "subj/02_empty.amc", "subj/02_cut.amc",
                           "subj/02_png.amc",   "noasf/02_01.amc",   "missing.bvh",       "bvh.silo"};
    for (const char* f : files) {
        const std::string q = std::string("'") + f + "'";
        const std::vector<bad_case> rows = {
            {"silo-mocap", "info " + q, f},
            {"silo-mocap", "positions " + q + " -o out.json", f},
            {"silo-mocap", "retarget " + q + " -o out.csv", f},
            {"silo-pack", q + " -o out.silo --quiet --threads 1", f},
            {"silo-render", q + " -o render --quiet", f},
            {"silo-gltf", q + " -o out.glb --quiet", f},
        };
        for (const bad_case& c : rows) check_rejected(dir, c);
    }
    // No frames at all: nothing to render, pack or export (info may describe it).
    for (const bad_case& c : std::vector<bad_case>{{"silo-pack", "frames_0.bvh -o out.silo --quiet", "frames_0.bvh"},
                                                   {"silo-render", "frames_0.bvh -o render --quiet", "frames_0.bvh"},
                                                   {"silo-gltf", "frames_0.bvh -o out.glb --quiet", "frames_0.bvh"},
                                                   {"silo-mocap", "retarget frames_0.bvh -o out.csv", "frames_0.bvh"},
                                                   {"silo-pack", "no_mocap -o out.silo --quiet", "no_mocap"}})
        check_rejected(dir, c);
    fs::remove_all(dir);
}

TEST_CASE("bad input: silo-pack --inspect refuses what is not a valid library, naming it") {
    if (!have_tools()) {
        MESSAGE("tools not built (SILO_BUILD_TOOLS=OFF): skipping");
        return;
    }
    const fs::path dir = make_bad_files("inspect");
    for (const char* f : {"bvh.silo", "png.silo", "empty.silo", "cut.silo", "huge_counts.silo", "missing.silo", "empty_dir"})
        check_rejected(dir, {"silo-pack", std::string("--inspect '") + f + "'", f});
    // The uncut seed is fine (so the rejections above are about the damage).
    const auto ok = run_tool(dir, "silo-pack",
                             "--inspect " + quote(silo::test::source_dir() / "fuzz/corpus/silo/walk_02_01_2az.silo"));
    CHECK_MESSAGE(ok.exit_code == 0, ok.output);
    fs::remove_all(dir);
}

TEST_CASE("bad input: silo-segment refuses broken frames and streams, naming them") {
    if (!have_tools()) {
        MESSAGE("tools not built (SILO_BUILD_TOOLS=OFF): skipping");
        return;
    }
    const fs::path dir = make_bad_files("segment");
    const std::vector<bad_case> rows = {
        {"silo-segment", "empty_dir -o masks", "empty_dir"},
        {"silo-segment", "not_images -o masks", "not_images"},
        {"silo-segment", "huge_pgm -o masks", "huge_pgm/f001.pgm"},   // 100000 x 100000 declared
        {"silo-segment", "cut_pgm -o masks", "cut_pgm/f001.pgm"},     // 4000 x 4000 declared, 3 bytes
        {"silo-segment", "cut_png -o masks", "cut_png/f001.png"},
        {"silo-segment", "bvh_png -o masks", "bvh_png/f001.png"},     // a BVH named .png
        {"silo-segment", "mixed_sizes -o masks", "mixed_sizes"},
        {"silo-segment", "empty.y4m -o masks", "empty.y4m"},
        {"silo-segment", "huge.y4m -o masks", "huge.y4m"},            // 16384 x 16384 declared
        {"silo-segment", "big_cut.y4m -o masks", "big_cut.y4m"},      // 4000 x 4000 declared, 3 bytes
        {"silo-segment", "cut.y4m -o masks", "cut.y4m"},
        {"silo-segment", "png.y4m -o masks", "png.y4m"},
        {"silo-segment", "missing_dir -o masks", "missing_dir"},
        {"silo-segment", "huge.y4m -o masks --background online", "huge.y4m"},
        {"silo-segment", "- -o masks --background online < huge.y4m", "<stdin>"},
        {"silo-segment", "- -o masks --background online < png.y4m", "<stdin>"},
    };
    for (const bad_case& c : rows) check_rejected(dir, c);
    fs::remove_all(dir);
}

TEST_CASE("bad input: silo-segment's documented degraded results (nobody, two people, all foreground)") {
    if (!have_tools()) {
        MESSAGE("tools not built (SILO_BUILD_TOOLS=OFF): skipping");
        return;
    }
    const fs::path dir = silo::test::fresh_temp_dir("bad-input-degraded");
    constexpr int n = 12;
    // Nobody: an empty scene.  Two people: a tall bright one and a smaller dark one, walking,
    // in the last three frames.  All foreground: the last frame is white from edge to edge.
    for (int k = 0; k < n; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "f%03d.png", k + 1);
        write_file(dir / "nobody" / name, frame_png({}));
        const int s = 3 * k;
        write_file(dir / "two" / name, k < n - 3 ? frame_png({})
                                                 : frame_png({{2 + s - 27, 6, 14 + s - 27, 44, 230},
                                                              {44, 18 + (k % 2), 52, 40 + (k % 2), 20}}));
        write_file(dir / "white" / name, k < n - 1 ? frame_png({}) : frame_png({}, 255));
    }

    SUBCASE("nobody in the frames: every mask is empty and the summary says so") {
        const auto r = run_tool(dir, "silo-segment", "nobody -o m_nobody");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        CHECK(r.output.find("(12 empty frames)") != std::string::npos);
        const auto areas = mask_areas(dir / "m_nobody");
        CHECK(areas == std::vector<std::size_t>(n, 0));
    }
    SUBCASE("two people: the larger one only (--keep largest); both with --keep all") {
        std::vector<silo::io::image8> masks;
        const auto r = run_tool(dir, "silo-segment", "two -o m_two --quiet");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        const auto areas = mask_areas(dir / "m_two", &masks);
        REQUIRE(areas.size() == std::size_t(n));
        for (int k = 0; k < n; ++k) {
            INFO("frame " << k + 1);
            const silo::io::image8& m = masks[std::size_t(k)];
            std::size_t small = 0;
            for (int y = 18; y < 41; ++y)
                for (int x = 44; x < 52; ++x) small += m.pixels[std::size_t(y) * fw + x] != 0;
            CHECK(small == 0); // the smaller person is never kept
            if (k >= n - 3) CHECK(areas[std::size_t(k)] >= 300);  // the 12 x 38 one is
            else CHECK(areas[std::size_t(k)] == 0);
        }
        const auto all = run_tool(dir, "silo-segment", "two -o m_two_all --quiet --keep all");
        REQUIRE_MESSAGE(all.exit_code == 0, all.output);
        std::vector<silo::io::image8> masks_all;
        mask_areas(dir / "m_two_all", &masks_all);
        std::size_t small = 0;
        for (int y = 18; y < 41; ++y)
            for (int x = 44; x < 52; ++x) small += masks_all[std::size_t(n - 1)].pixels[std::size_t(y) * fw + x] != 0;
        CHECK(small >= 100);
    }
    SUBCASE("an all-foreground frame: that frame's mask, the others empty, and a warning naming it") {
        const auto r = run_tool(dir, "silo-segment", "white -o m_white");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        const auto areas = mask_areas(dir / "m_white");
        REQUIRE(areas.size() == std::size_t(n));
        for (int k = 0; k < n - 1; ++k) CHECK(areas[std::size_t(k)] == 0);
        CHECK(areas.back() >= std::size_t(fw * fh * 9 / 10));
        INFO(r.output);
        CHECK(r.output.find("warning: 1 frames are over 90% foreground, the first is frame 12 of white") !=
              std::string::npos);
    }
    fs::remove_all(dir);
}
