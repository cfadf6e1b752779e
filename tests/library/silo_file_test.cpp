// The .silo container: layout, round trip, and rejection of every corruption.
#include "support.hpp"

#include "silo/io/silo_file_writer.hpp"
#include "silo/library/silo_file.hpp"

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace {

std::vector<unsigned char> sample_file() {
    silo::io::silo_file_builder b;
    const std::vector<float> poses = {1.f, 2.f, 3.f, 4.f, 5.f, 6.f};
    const std::vector<std::int16_t> traces = {-3, 7, 11, 0, 1, 2, 3};
    const std::string meta = "{\"name\": \"test\"}";
    b.add_array<float>(silo::silo_tag("POSE"), poses);
    b.add_array<std::int16_t>(silo::silo_tag("TURN"), traces);
    b.add_section(silo::silo_tag("META"), {reinterpret_cast<const unsigned char*>(meta.data()), meta.size()});
    return b.serialize();
}

} // namespace

TEST_CASE("library: crc32 has the standard check value") {
    const char s[] = "123456789";
    CHECK(silo::crc32(s, 9) == 0xCBF43926u);
    CHECK(silo::crc32(s, 0) == 0u);
}

TEST_CASE("library: a .silo container round-trips and is read in place") {
    const auto bytes = sample_file();
    CHECK(bytes.size() % 64 != 0); // the last section is not padded
    silo::silo_file_view v;
    const auto err = silo::silo_file_view::open(bytes.data(), bytes.size(), v);
    REQUIRE_MESSAGE(!err, err.message);
    CHECK(v.section_count() == 3);
    const auto pose = v.find(silo::silo_tag("POSE"));
    REQUIRE(pose);
    CHECK(pose.offset % 64 == 0);
    const auto f = pose.as<float>();
    REQUIRE(f.size() == 6);
    CHECK(f[0] == 1.f);
    CHECK(f[5] == 6.f);
    CHECK(f.data() == reinterpret_cast<const float*>(bytes.data() + pose.offset)); // no copy
    const auto t = v.find(silo::silo_tag("TURN")).as<std::int16_t>();
    REQUIRE(t.size() == 7);
    CHECK(t[0] == -3);
    CHECK(v.find(silo::silo_tag("TURN")).as<float>().empty()); // wrong type is refused
    const auto meta = v.find(silo::silo_tag("META"));
    CHECK(std::string(reinterpret_cast<const char*>(meta.data), meta.size) == "{\"name\": \"test\"}");
    CHECK_FALSE(v.find(silo::silo_tag("NONE")));
    // The required size is known before writing, and a short buffer is refused.
    silo::io::silo_file_builder b;
    CHECK(b.required_bytes() == 64);
    std::vector<unsigned char> small(10);
    CHECK(b.serialize_into(small) == 0);
}

TEST_CASE("library: truncation at every length is rejected") {
    const auto bytes = sample_file();
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        silo::silo_file_view v;
        const auto err = silo::silo_file_view::open(bytes.data(), n, v);
        CAPTURE(n);
        CHECK(err);
        CHECK(v.empty());
    }
    // Trailing bytes too.
    auto longer = bytes;
    longer.push_back(0);
    silo::silo_file_view v;
    CHECK(silo::silo_file_view::open(longer.data(), longer.size(), v).status == silo::silo_file_status::size_mismatch);
}

TEST_CASE("library: a change to any single byte is rejected") {
    const auto bytes = sample_file();
    std::mt19937 rng(12345);
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        for (int trial = 0; trial < 3; ++trial) {
            auto bad = bytes;
            const auto delta = static_cast<unsigned char>(1 + rng() % 255);
            bad[i] = static_cast<unsigned char>(bad[i] ^ delta);
            silo::silo_file_view v;
            const auto err = silo::silo_file_view::open(bad.data(), bad.size(), v);
            CAPTURE(i);
            CHECK(err);
            CHECK(v.empty());
        }
    }
}

TEST_CASE("library: hostile headers are rejected without reading out of bounds") {
    // A header whose CRC is right but whose fields lie: rebuild the header CRC after each edit.
    const auto good = sample_file();
    auto with = [&](std::size_t off, std::uint64_t value, int width) {
        auto b = good;
        for (int i = 0; i < width; ++i) b[off + i] = static_cast<unsigned char>(value >> (8 * i));
        const std::uint32_t c = silo::crc32(b.data(), silo::silo_file_layout::off_header_crc);
        for (int i = 0; i < 4; ++i) b[silo::silo_file_layout::off_header_crc + i] = static_cast<unsigned char>(c >> (8 * i));
        silo::silo_file_view v;
        return silo::silo_file_view::open(b.data(), b.size(), v).status;
    };
    namespace L = silo::silo_file_layout;
    using st = silo::silo_file_status;
    CHECK(with(L::off_version_major, 2, 2) == st::unsupported_version);
    CHECK(with(L::off_section_count, 0xFFFFFFFFu, 4) == st::too_many_sections);
    CHECK(with(L::off_section_count, 1000, 4) == st::table_out_of_bounds);
    CHECK(with(L::off_table_offset, ~0ull - 7, 8) == st::table_out_of_bounds);
    CHECK(with(L::off_file_bytes, ~0ull, 8) == st::truncated);
    CHECK(with(L::off_alignment, 48, 4) == st::header_corrupt);
    CHECK(with(L::off_section_count, 2, 4) == st::table_corrupt);
    CHECK(with(L::off_version_minor, 7, 2) == st::ok); // newer minor versions stay readable
}

TEST_CASE("library: hostile section entries are rejected without reading out of bounds") {
    namespace L = silo::silo_file_layout;
    using st = silo::silo_file_status;
    const auto good = sample_file();
    // Edit a field of entry `i`, then fix the table and header checksums so only the lie remains.
    auto with = [&](std::size_t i, std::size_t field, std::uint64_t value, int width) {
        auto b = good;
        const std::size_t e = L::header_bytes + i * L::section_entry_bytes + field;
        for (int k = 0; k < width; ++k) b[e + k] = static_cast<unsigned char>(value >> (8 * k));
        const std::uint32_t tc = silo::crc32(b.data() + L::header_bytes, 3 * L::section_entry_bytes);
        for (int k = 0; k < 4; ++k) b[L::off_table_crc + k] = static_cast<unsigned char>(tc >> (8 * k));
        const std::uint32_t hc = silo::crc32(b.data(), L::off_header_crc);
        for (int k = 0; k < 4; ++k) b[L::off_header_crc + k] = static_cast<unsigned char>(hc >> (8 * k));
        silo::silo_file_view v;
        return silo::silo_file_view::open(b.data(), b.size(), v).status;
    };
    CHECK(with(0, L::entry_offset, ~0ull - 63, 8) == st::section_out_of_bounds);
    CHECK(with(0, L::entry_size, ~0ull, 8) == st::section_out_of_bounds);
    CHECK(with(1, L::entry_size, 1u << 20, 8) == st::section_out_of_bounds);
    CHECK(with(0, L::entry_offset, 72, 8) == st::section_misaligned);
    CHECK(with(1, L::entry_offset, 128, 8) == st::section_overlap);
    CHECK(with(0, L::entry_offset, 64, 8) == st::section_overlap); // on top of the table
    CHECK(with(1, L::entry_tag, silo::silo_tag("POSE"), 4) == st::duplicate_section);
    CHECK(with(0, L::entry_count, 0xFFFFFFFFu, 4) == st::bad_count);
    CHECK(with(0, L::entry_stride, 0xFFFFFFFFu, 4) == st::bad_count);
    CHECK(with(2, L::entry_crc, 0, 4) == st::section_corrupt);
}
