// BVH reader: valid quirks, exact error positions, limits, and write/re-read.
#include "support.hpp"

#include "silo/io/bvh.hpp"

#include <cmath>
#include <string>

using silo::io::parse_status;

namespace {

silo::io::parse_result parse_text(const std::string& s, silo::io::motion& m, const silo::io::bvh_options& o = {}) {
    return silo::io::read_bvh(std::span<const char>(s.data(), s.size()), m, o, "test.bvh");
}

} // namespace

TEST_CASE("bvh: tiny file gives joints, channels, frames and FK") {
    silo::io::motion m;
    const auto r = silo::io::read_bvh_file((silo::test::data_dir() / "bvh/valid/tiny.bvh").string(), m);
    REQUIRE_MESSAGE(r.ok(), r.description());
    REQUIRE(m.joints.size() == 3);
    CHECK(m.joints[0].name == "Hips");
    CHECK(m.joints[1].name == "Leg");
    CHECK(m.joints[1].parent == 0);
    CHECK(m.joints[2].end_site);
    CHECK(m.joints[2].name == "EndSite_Leg");
    CHECK(m.channel_count == 9);
    CHECK(m.frame_count == 2);
    CHECK(m.frame_time == doctest::Approx(0.0083333));
    CHECK(m.joints[1].first_channel == 6);
    CHECK(m.joints[1].channels[1] == silo::io::channel_type::x_rotation);
    // Frame 0: root at (0,1,0); Leg's Zrotation 90 turns its end site (0,-3,0) to (3,0,0).
    auto p = silo::io::joint_positions(m, 0);
    CHECK((p[1] - Eigen::Vector3d(1, -1, 0)).norm() < 1e-12);
    CHECK((p[2] - Eigen::Vector3d(4, -1, 0)).norm() < 1e-12);
    // Frame 1: root Zrotation 90 turns the leg offset (1,-2,0) to (2,1,0).
    p = silo::io::joint_positions(m, 1);
    CHECK((p[1] - Eigen::Vector3d(3, 2, 0)).norm() < 1e-12);
}

TEST_CASE("bvh: CRLF and LF mixed, tabs, '+' signs, exponents, blank lines between frames") {
    silo::io::motion m;
    const auto r = silo::io::read_bvh_file((silo::test::data_dir() / "bvh/valid/crlf_tabs_mixed.bvh").string(), m);
    REQUIRE_MESSAGE(r.ok(), r.description());
    CHECK(m.frame_count == 2);
    CHECK(m.frame_time == doctest::Approx(0.01));
    CHECK(m.values[0] == doctest::Approx(1.5));
    CHECK(m.values[1] == doctest::Approx(-2.0));
    CHECK(m.values[2] == doctest::Approx(0.3));
    CHECK(m.values[6] == doctest::Approx(4.0));
}

TEST_CASE("bvh: invalid files report the exact status, line and column") {
    struct row {
        const char* file;
        parse_status status;
        std::size_t line, column;
        const char* message_part;
    };
    const row rows[] = {
        {"empty.bvh", parse_status::unexpected_end, 1, 1, "expected HIERARCHY"},
        {"bad_keyword.bvh", parse_status::unexpected_token, 1, 1, "expected HIERARCHY"},
        {"truncated_hierarchy.bvh", parse_status::unexpected_end, 5, 1, "inside joint 'Hips'"},
        {"no_motion.bvh", parse_status::unexpected_end, 16, 1, "expected MOTION"},
        {"missing_brace.bvh", parse_status::unexpected_token, 15, 1, "found 'MOTION'"},
        {"unknown_channel.bvh", parse_status::unknown_channel, 9, 34, "unknown channel 'Wrotation'"},
        {"bad_channel_count.bvh", parse_status::bad_number, 9, 12, "channel count '7'"},
        {"bad_number.bvh", parse_status::bad_number, 8, 12, "bad number '-2x'"},
        {"duplicate_name.bvh", parse_status::duplicate_name, 6, 8, "'Hips' used twice"},
        {"huge_frames.bvh", parse_status::limit_exceeded, 17, 9, "over the limit"},
        {"negative_frame_time.bvh", parse_status::invalid_value, 18, 13, "must be positive"},
        {"short_frame.bvh", parse_status::count_mismatch, 19, 17, "frame 0 has 8 values, expected 9"},
        {"long_frame.bvh", parse_status::count_mismatch, 20, 20, "frame 1 has 10 values, expected 9"},
        {"nan_value.bvh", parse_status::bad_number, 19, 5, "bad number 'nan' in frame 0"},
        {"truncated_motion.bvh", parse_status::unexpected_end, 20, 1, "after 1 frames, expected 2"},
        {"extra_frame.bvh", parse_status::count_mismatch, 20, 1, "data after the last of the 1 frames"},
    };
    for (const row& t : rows) {
        CAPTURE(t.file);
        silo::io::motion m;
        m.frame_count = 12345; // must be left untouched on failure
        const auto path = silo::test::data_dir() / "bvh/invalid" / t.file;
        REQUIRE(std::filesystem::exists(path));
        const auto r = silo::io::read_bvh_file(path.string(), m);
        CAPTURE(r.description());
        CHECK(r.status == t.status);
        CHECK(r.line == t.line);
        CHECK(r.column == t.column);
        CHECK(r.description().find(t.message_part) != std::string::npos);
        CHECK(r.description().find(t.file) != std::string::npos);
        CHECK(m.frame_count == 12345);
    }
}

TEST_CASE("bvh: a joint name with a brace is refused (it could not be written back)") {
    // Found by the round-trip fuzz harness: "ROOT ab{{" read as 'ab{', written as "ROOT ab{".
    const std::string s = "HIERARCHY\nROOT ab{{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 1\n";
    silo::io::motion m;
    const auto r = parse_text(s, m);
    CHECK(r.status == parse_status::invalid_value);
    CHECK(r.line == 2);
    CHECK(r.column == 6);
    const std::string ok = "HIERARCHY\nROOT Hips {\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 1\n";
    CHECK(parse_text(ok, m).ok()); // a brace on the name's line is still fine
    CHECK(m.joints[0].name == "Hips");
}

TEST_CASE("bvh: a missing file is an io_error naming the file") {
    silo::io::motion m;
    const auto r = silo::io::read_bvh_file("no/such/file.bvh", m);
    CHECK(r.status == parse_status::io_error);
    CHECK(r.description().find("no/such/file.bvh") != std::string::npos);
}

TEST_CASE("bvh: limits are checked before allocating") {
    const std::string base = silo::test::read_text(silo::test::data_dir() / "bvh/valid/tiny.bvh");
    silo::io::motion m;
    SUBCASE("joints") {
        silo::io::bvh_options o;
        o.max_joints = 2;
        const auto r = parse_text(base, m, o);
        CHECK(r.status == parse_status::limit_exceeded);
        CHECK(r.line == 10);
    }
    SUBCASE("channels") {
        silo::io::bvh_options o;
        o.max_channels = 8;
        const auto r = parse_text(base, m, o);
        CHECK(r.status == parse_status::limit_exceeded);
        CHECK(r.line == 9);
    }
    SUBCASE("values") {
        silo::io::bvh_options o;
        o.max_values = 17; // 2 frames x 9 channels = 18
        const auto r = parse_text(base, m, o);
        CHECK(r.status == parse_status::limit_exceeded);
        CHECK(r.line == 17);
    }
    SUBCASE("line length") {
        silo::io::bvh_options o;
        o.max_line_length = 100;
        std::string s = base;
        s.insert(s.find("Frames"), std::string(200, ' ') + "\n");
        const auto r = parse_text(s, m, o);
        CHECK(r.status == parse_status::limit_exceeded);
        CHECK(r.line == 17);
    }
    SUBCASE("depth") {
        std::string s = "HIERARCHY\n";
        for (int i = 0; i < 300; ++i) s += (i == 0 ? "ROOT j" : "JOINT j") + std::to_string(i) + "\n{\nOFFSET 0 0 0\n";
        const auto r = parse_text(s, m);
        CHECK(r.status == parse_status::limit_exceeded);
    }
}

TEST_CASE("bvh: write then read gives the same motion") {
    silo::io::motion a;
    REQUIRE(silo::io::read_bvh_file((silo::test::data_dir() / "bvh/valid/tiny.bvh").string(), a).ok());
    const std::string text = silo::io::write_bvh(a);
    silo::io::motion b;
    const auto r = parse_text(text, b);
    REQUIRE_MESSAGE(r.ok(), r.description());
    REQUIRE(b.joints.size() == a.joints.size());
    CHECK(b.values == a.values);
    for (std::size_t f = 0; f < a.frame_count; ++f) {
        const auto pa = silo::io::joint_positions(a, f);
        const auto pb = silo::io::joint_positions(b, f);
        for (std::size_t j = 0; j < pa.size(); ++j) CHECK((pa[j] - pb[j]).norm() < 1e-9);
    }
}

TEST_CASE("bvh: every shared file survives write and re-read") {
    const auto shared = silo::test::shared_dir();
    if (shared.empty()) {
        MESSAGE(silo::test::no_shared_message());
        return;
    }
    for (const auto& e : std::filesystem::recursive_directory_iterator(shared / "data/mocap/bvh")) {
        if (e.path().extension() != ".bvh") continue;
        CAPTURE(e.path().string());
        silo::io::motion a, b;
        REQUIRE(silo::io::read_bvh_file(e.path().string(), a).ok());
        const std::string text = silo::io::write_bvh(a);
        REQUIRE(parse_text(text, b).ok());
        double worst = 0;
        for (std::size_t f = 0; f < a.frame_count; f += 37) {
            const auto pa = silo::io::joint_positions(a, f);
            const auto pb = silo::io::joint_positions(b, f);
            for (std::size_t j = 0; j < pa.size(); ++j) worst = std::max(worst, (pa[j] - pb[j]).norm());
        }
        CHECK(worst < 1e-4);
    }
}
