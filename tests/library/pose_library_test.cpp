// Library building and the library sections: counts, determinism, corruption.
#include "support.hpp"
#include "library/test_library.hpp"

#include "silo/io/library_builder.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/library/silo_file.hpp"

#include <random>
#include <memory>
#include <vector>

namespace {

using small_library = silo::test::test_library;

const small_library& library_09_06() {
    static const auto s = silo::test::build_test_library({"09/09_06.amc"}, [](silo::io::library_build_options& o) {
        o.azimuth_count = 8; o.prune_threshold_m = 0.08; o.render_height_px = 96;
    });
    return *s;
}

} // namespace

TEST_CASE("library: a built library has consistent counts and opens in place") {
    const small_library& s = library_09_06();
    REQUIRE(s.lib.poses.size() > 5);
    CHECK(s.lib.poses.size() < 141); // pruning removed some of the 141 frames
    CHECK(s.lib.trials.size() == 1);
    CHECK(s.lib.trials[0].frames == 141);
    CHECK(s.lib.trials[0].poses_kept == s.lib.poses.size());
    CHECK(s.lib.empty_views == 0);
    CHECK(s.lib.clipped_views == 0);
    silo::silo_file_view file;
    REQUIRE(!silo::silo_file_view::open(s.bytes.data(), s.bytes.size(), file));
    silo::pose_library_view lib;
    const auto e = silo::pose_library_view::open(file, lib);
    REQUIRE_MESSAGE(!e, e.message);
    CHECK(lib.header().pose_count == s.lib.poses.size());
    CHECK(lib.views_per_pose() == 8);
    CHECK(lib.views().size() == s.lib.poses.size() * 8);
    CHECK(lib.pose_of_view(17) == 2);
    CHECK(lib.direction_of_view(17).azimuth == doctest::Approx(2 * 3.14159265 / 8));
    CHECK(lib.metadata().find("09_06.amc") != std::string_view::npos);
    // The NBRS rows add (1 + K) x 4 bytes per pose, shared by its 8 views.
    const double per_pose = 4.0 * (1 + s.options.neighbours);
    CHECK(double(s.bytes.size()) / double(lib.views().size()) < 256.0 + per_pose / 8.0 + 4096.0 / double(lib.views().size()));
    for (const auto& p : lib.poses()) CHECK(p.parameters[0] == 0.0f); // yaw removed
}

TEST_CASE("library: pruning keeps every frame when the threshold is 0 and one pose when it is huge") {
    const std::string f = (silo::test::source_dir() / "data/mocap/asf-amc/09/09_06.amc").string();
    silo::io::library_build_options o;
    o.azimuth_count = 1;
    o.render_height_px = 32;
    silo::io::built_library lib;
    std::string err;
    o.prune_threshold_m = 1e9;
    REQUIRE(silo::io::build_library({f}, o, lib, err));
    CHECK(lib.poses.size() == 1);
    o.prune_threshold_m = 0.0;
    REQUIRE(silo::io::build_library({f}, o, lib, err));
    CHECK(lib.poses.size() >= 140); // identical consecutive frames may still be dropped
}

TEST_CASE("library: each stored view is reproduced exactly and is its own nearest neighbour") {
    const small_library& s = library_09_06();
    for (std::size_t p = 0; p < s.lib.poses.size(); p += 7) {
        silo::pose_vector q;
        for (int i = 0; i < 38; ++i) q[i] = s.lib.poses[p].parameters[i];
        for (std::size_t v = 0; v < s.lib.directions.size(); v += 3) {
            silo::silhouette_descriptor d{};
            REQUIRE(silo::io::describe_library_view(q, s.lib.directions[v], s.options, d));
            const auto& stored = s.lib.views[p * s.lib.directions.size() + v];
            CHECK(std::memcmp(&d, &stored, sizeof d) == 0);
            // Nearest by turning distance: distance 0 to itself, and no other view is closer.
            float best = 1e9f;
            for (const auto& other : s.lib.views) best = std::min(best, silo::turning_distance_q(d.turning, other.turning));
            CHECK(best == 0.0f);
        }
    }
}

TEST_CASE("library: truncation at every section boundary and random byte changes are rejected") {
    const small_library& s = library_09_06();
    silo::silo_file_view file;
    REQUIRE(!silo::silo_file_view::open(s.bytes.data(), s.bytes.size(), file));
    std::vector<std::size_t> cuts = {0, 1, 63, 64, 65};
    for (std::uint32_t i = 0; i < file.section_count(); ++i) {
        const auto sec = file.section(i);
        for (std::size_t c : {sec.offset - 1, sec.offset, sec.offset + 1, sec.offset + sec.size - 1, sec.offset + sec.size})
            if (c < s.bytes.size()) cuts.push_back(c);
    }
    for (std::size_t c : cuts) {
        silo::silo_file_view v;
        CAPTURE(c);
        CHECK(silo::silo_file_view::open(s.bytes.data(), c, v));
    }
    std::mt19937 rng(31337);
    for (int trial = 0; trial < 300; ++trial) {
        std::vector<unsigned char> bad = s.bytes;
        const std::size_t at = rng() % bad.size();
        bad[at] = static_cast<unsigned char>(bad[at] ^ (1u + rng() % 255u));
        silo::silo_file_view v;
        CAPTURE(at);
        CHECK(silo::silo_file_view::open(bad.data(), bad.size(), v));
    }
}
