// The NBRS section: the neighbour search is exact, the table round-trips through a .silo file,
// files without it still load, and corrupt tables are rejected with the byte offset of the field.
#include "support.hpp"
#include "library/test_library.hpp"

#include "silo/io/library_builder.hpp"
#include "silo/io/silo_file_writer.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/library/pose_neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <string>
#include <memory>
#include <vector>

namespace {

using neighbour_library = silo::test::test_library;

const neighbour_library& library_09_06() {
    static const auto s = silo::test::build_test_library({"09/09_06.amc"}, [](silo::io::library_build_options& o) {
        o.azimuth_count = 4; o.prune_threshold_m = 0.05; o.render_height_px = 64; o.neighbours = 8; o.neighbour_threshold_m = 0.15;
    });
    return *s;
}

// Brute-force reference: per point, the k nearest others within the radius, (distance, index) order.
std::vector<std::uint32_t> brute_force(const std::vector<float>& pts, std::size_t n, std::size_t dims, std::uint32_t k,
                                       double radius) {
    const std::size_t w = 1 + k;
    std::vector<std::uint32_t> rows(n * w, silo::pose_neighbour_unused);
    for (std::size_t i = 0; i < n; ++i) {
        std::vector<std::pair<double, std::uint32_t>> c;
        for (std::size_t j = 0; j < n; ++j) {
            if (j == i) continue;
            double s = 0;
            for (std::size_t d = 0; d < dims; ++d) {
                const double e = double(pts[i * dims + d]) - double(pts[j * dims + d]);
                s += e * e;
            }
            if (s <= radius * radius) c.push_back({s, std::uint32_t(j)});
        }
        std::sort(c.begin(), c.end());
        if (c.size() > k) c.resize(k);
        rows[i * w] = std::uint32_t(c.size());
        for (std::size_t m = 0; m < c.size(); ++m) rows[i * w + 1 + m] = c[m].second;
    }
    return rows;
}

// The library's sections with NBRS replaced by `nbrs` (or left out when empty).
std::vector<unsigned char> with_nbrs(const std::vector<unsigned char>& bytes, const std::vector<unsigned char>* nbrs,
                                     std::uint32_t count) {
    silo::silo_file_view f;
    REQUIRE_FALSE(silo::silo_file_view::open(bytes.data(), bytes.size(), f));
    silo::io::silo_file_builder b;
    for (std::uint32_t i = 0; i < f.section_count(); ++i) {
        const silo::silo_section s = f.section(i);
        if (s.tag != silo::tag_pose_neighbours) b.add_section(s.tag, s.bytes(), s.count, s.stride);
    }
    if (nbrs) b.add_section(silo::tag_pose_neighbours, *nbrs, count, 0);
    return b.serialize();
}

struct opened {
    silo::library_error error;
    silo::pose_library_view lib;
    std::uint64_t nbrs_offset = 0;
};

opened open_bytes(const std::vector<unsigned char>& bytes) {
    opened o;
    silo::silo_file_view f;
    const silo::silo_file_error fe = silo::silo_file_view::open(bytes.data(), bytes.size(), f);
    REQUIRE_MESSAGE(!fe, fe.message);
    if (const silo::silo_section s = f.find(silo::tag_pose_neighbours)) o.nbrs_offset = s.offset;
    o.error = silo::pose_library_view::open(f, o.lib);
    return o;
}

std::vector<unsigned char> nbrs_bytes(const silo::io::built_library& lib) {
    std::vector<unsigned char> nb(sizeof(silo::pose_neighbour_header) + lib.neighbour_rows.size() * 4);
    std::memcpy(nb.data(), &lib.neighbour_header, sizeof lib.neighbour_header);
    std::memcpy(nb.data() + sizeof lib.neighbour_header, lib.neighbour_rows.data(), lib.neighbour_rows.size() * 4);
    return nb;
}

void put_u32(std::vector<unsigned char>& b, std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, 4); }

} // namespace

TEST_CASE("neighbours: the swept search equals brute force, on any thread count") {
    // Clustered points in 60 dimensions with most of the spread in a few directions, like poses.
    std::mt19937 rng(11);
    std::normal_distribution<float> g(0.0f, 1.0f);
    const std::size_t n = 600, dims = 60;
    std::vector<float> centres(8 * dims), pts(n * dims);
    for (auto& c : centres) c = 0.3f * g(rng);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t d = 0; d < dims; ++d)
            pts[i * dims + d] = centres[(i % 8) * dims + d] + (d < 4 ? 0.1f : 0.01f) * g(rng);
    for (const std::uint32_t k : {1u, 5u, 32u})
        for (const double radius : {0.05, 0.15, 10.0}) {
            CAPTURE(k);
            CAPTURE(radius);
            const auto want = brute_force(pts, n, dims, k, radius);
            for (const unsigned threads : {1u, 3u}) {
                std::vector<std::uint32_t> got;
                std::uint64_t compared = 0;
                silo::io::find_pose_neighbours(pts, n, dims, k, radius, threads, got, &compared);
                CHECK(got == want);
                CHECK(compared <= std::uint64_t(n) * (n - 1));
            }
        }
}

TEST_CASE("neighbours: silo-pack's table round-trips and holds near poses only, nearest first") {
    const neighbour_library& s = library_09_06();
    const opened o = open_bytes(s.bytes);
    REQUIRE_MESSAGE(!o.error, o.error.message);
    const silo::pose_neighbour_table& t = o.lib.neighbours();
    REQUIRE_FALSE(t.empty());
    CHECK(t.max_neighbours() == 8);
    CHECK(t.pose_count() == s.lib.poses.size());
    CHECK(t.threshold_m() == doctest::Approx(0.15));
    std::size_t total = 0;
    for (std::size_t p = 0; p < s.lib.poses.size(); ++p) {
        float a[60], b[60];
        silo::io::pose_neighbour_feature(s.lib.poses[p], a);
        double last = 0;
        for (const std::uint32_t q : t.of(p)) {
            REQUIRE(q < s.lib.poses.size());
            CHECK(q != p);
            silo::io::pose_neighbour_feature(s.lib.poses[q], b);
            double d2 = 0;
            for (int i = 0; i < 60; ++i) d2 += double(a[i] - b[i]) * double(a[i] - b[i]);
            CHECK(std::sqrt(d2) <= 0.15 + 1e-6);
            CHECK(std::sqrt(d2) >= last - 1e-6);
            last = std::sqrt(d2);
        }
        total += t.of(p).size();
    }
    CHECK(total > s.lib.poses.size()); // a run has near poses: on average more than one each
}

TEST_CASE("neighbours: a library without NBRS (older files, --neighbours 0) still loads") {
    const neighbour_library& s = library_09_06();
    const opened o = open_bytes(with_nbrs(s.bytes, nullptr, 0));
    REQUIRE_MESSAGE(!o.error, o.error.message);
    CHECK(o.lib.neighbours().empty());
    CHECK(o.lib.neighbours().max_neighbours() == 0);
    CHECK(o.lib.views().size() == s.lib.views.size());
}

TEST_CASE("neighbours: corrupt tables are rejected with the offset of the bad field") {
    const neighbour_library& s = library_09_06();
    const std::size_t k = s.lib.neighbour_header.max_neighbours, w = 1 + k;
    const std::uint32_t poses = std::uint32_t(s.lib.poses.size());
    // A pose with at least one neighbour, to corrupt.
    std::size_t p = 0;
    while (p < poses && s.lib.neighbour_rows[p * w] == 0) ++p;
    REQUIRE(p < poses);
    const std::size_t row = 16 + p * w * 4;
    struct bad_case {
        const char* name;
        std::size_t at; // byte inside NBRS to overwrite
        std::uint32_t value;
        const char* message;
        std::size_t offset; // expected byte offset inside NBRS
    };
    const std::uint32_t n0 = s.lib.neighbour_rows[p * w];
    const bad_case cases[] = {
        {"index past pose_count", row + 4, poses, "past pose_count", row + 4},
        {"index far past pose_count", row + 4, 0xFFFFFFF0u, "past pose_count", row + 4},
        {"count over K", row, std::uint32_t(k + 1), "more neighbours than max_neighbours", row},
        {"own neighbour", row + 4, std::uint32_t(p), "own neighbour", row + 4},
        {"unused slot not padding", row + 4 + 4 * n0, 0, "unused neighbour slot", row + 4 + 4 * n0},
        {"K = 0", 0, 0, "max_neighbours is not 1..256", 0},
        {"K over capacity", 0, 257, "max_neighbours is not 1..256", 0},
        {"pose_count", 4, poses + 1, "pose_count differs", 4},
        {"distance kind", 12, 7, "distance kind", 12},
        {"threshold NaN", 8, 0x7FC00000u, "threshold", 8},
        {"K changed (size no longer matches)", 0, std::uint32_t(k - 1), "NBRS size", 0},
    };
    for (const bad_case& c : cases) {
        CAPTURE(c.name);
        if (std::string(c.name) == "unused slot not padding" && n0 == k) continue; // no unused slot in this row
        std::vector<unsigned char> nb = nbrs_bytes(s.lib);
        put_u32(nb, c.at, c.value);
        const opened o = open_bytes(with_nbrs(s.bytes, &nb, poses));
        REQUIRE(o.error);
        CHECK(o.error.status == silo::library_status::bad_neighbours);
        CHECK(std::string(o.error.message).find(c.message) != std::string::npos);
        CHECK(o.error.offset == o.nbrs_offset + c.offset);
        CHECK(o.lib.empty());
        const std::string d = silo::io::describe(o.error, "lib.silo");
        CHECK(d.find("lib.silo: ") == 0);
        if (c.offset) CHECK(d.find("byte " + std::to_string(o.nbrs_offset + c.offset)) != std::string::npos);
    }
    // Truncated: shorter than its header, and one row short.
    std::vector<unsigned char> nb = nbrs_bytes(s.lib);
    for (const std::size_t len : {std::size_t(0), std::size_t(15), nb.size() - 4}) {
        CAPTURE(len);
        std::vector<unsigned char> cut(nb.begin(), nb.begin() + std::ptrdiff_t(len));
        const opened o = open_bytes(with_nbrs(s.bytes, &cut, poses));
        REQUIRE(o.error);
        CHECK(o.error.status == silo::library_status::bad_neighbours);
    }
    // Section count disagreeing with pose_count.
    const opened o = open_bytes(with_nbrs(s.bytes, &nb, poses - 1));
    CHECK(o.error.status == silo::library_status::bad_neighbours);
    // And the intact table passes the same path.
    const opened ok = open_bytes(with_nbrs(s.bytes, &nb, poses));
    CHECK_FALSE(ok.error);
}
