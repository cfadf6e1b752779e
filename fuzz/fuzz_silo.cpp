// fuzz_silo - libFuzzer harness for the .silo container and the library in it.
//
// What: the input is copied into a 64-byte aligned buffer of exactly its size
//   (as an mmap'd file would be, and so that ASan sees any read past the end)
//   and validated with silo_file_view::open.  A rejected input must come with
//   a message and a byte offset inside the input; one that fails a checksum is
//   tried again with its CRCs recomputed (else the fuzzer could hardly get past
//   them).  An accepted one:
//   * every section lies inside the input and count x stride fits its size;
//   * written back with silo::io::silo_file_builder (same tags, bytes, counts,
//     strides, alignment and minor version), it validates again, holds the
//     same sections, and writing that again gives the same bytes;
//   * if pose_library_view::open accepts it, one scan runs over all its views
//     with the scan kernels (scan_kernels.hpp): turning SAD against a query
//     taken from the input and border chamfer over a 256 x 256 grid filled
//     from the input.  Every score must be within its documented maximum
//     (128 x 255 and 56 x 255), a view scored against its own turning trace
//     must score 0, and an all-255 grid must give exactly 56 x 255;
//   * if the library has a neighbour table (NBRS), every row holds at most K
//     indices, each below pose_count and not the row's own pose, and pool A of
//     the restricted search (restricted_lookup.hpp), seeded with views taken
//     from the input, is a set of ascending in-range view runs.
// Memory: the input's size, twice over for the written copy; fixed buffers
//   for the scores.
// Build: see fuzz_bvh.cpp (replay main by default, libFuzzer with
//   -DSILO_FUZZ_ENGINE=libfuzzer).  Seeds: fuzz/corpus/silo/ (README there).
#include "fuzz_common.hpp"

#include "silo/io/silo_file_writer.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/library/restricted_lookup.hpp"
#include "silo/library/scan_kernels.hpp"
#include "silo/library/silo_file.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <span>
#include <vector>

namespace {

using silo::fuzz::fail;

struct aligned_copy {
    explicit aligned_copy(const std::uint8_t* data, std::size_t n) : size(n) {
        if (n) {
            bytes = static_cast<unsigned char*>(::operator new(n, std::align_val_t{64}));
            std::memcpy(bytes, data, n);
        }
    }
    ~aligned_copy() {
        if (bytes) ::operator delete(bytes, std::align_val_t{64});
    }
    aligned_copy(const aligned_copy&) = delete;
    aligned_copy& operator=(const aligned_copy&) = delete;
    unsigned char* bytes = nullptr;
    std::size_t size = 0;
};

void check_sections(const silo::silo_file_view& f, std::size_t size) {
    for (std::uint32_t i = 0; i < f.section_count(); ++i) {
        const silo::silo_section s = f.section(i);
        if (!s || s.offset > size || s.size > size - s.offset) fail("section outside the validated file", i);
        if (std::uint64_t(s.count) * s.stride > s.size) fail("count x stride over the section size", i);
        // Touch every byte (ASan checks the bounds the validator promised).
        (void)silo::crc32(s.data, static_cast<std::size_t>(s.size));
        if (f.find(s.tag).offset != s.offset) fail("find(tag) does not return the tagged section", i);
    }
}

std::vector<unsigned char> write_back(const silo::silo_file_view& f, std::uint32_t alignment) {
    silo::io::silo_file_builder b;
    b.set_alignment(alignment);
    b.set_version_minor(f.version_minor());
    for (std::uint32_t i = 0; i < f.section_count(); ++i) {
        const silo::silo_section s = f.section(i);
        b.add_section(s.tag, s.bytes(), s.count, s.stride);
    }
    return b.serialize();
}

void require_same_sections(const silo::silo_file_view& a, const silo::silo_file_view& b) {
    if (a.section_count() != b.section_count()) fail("written file: section count", b.section_count());
    if (a.version_minor() != b.version_minor()) fail("written file: minor version");
    for (std::uint32_t i = 0; i < a.section_count(); ++i) {
        const silo::silo_section x = a.section(i), y = b.section(i);
        if (x.tag != y.tag || x.size != y.size || x.count != y.count || x.stride != y.stride)
            fail("written file: section header differs", i);
        if (x.size && std::memcmp(x.data, y.data, static_cast<std::size_t>(x.size)) != 0)
            fail("written file: section bytes differ", i);
    }
}

void scan_library(const silo::pose_library_view& lib, const std::uint8_t* data, std::size_t size) {
    const auto views = lib.views();
    const auto& h = lib.header();
    if (views.size() != std::size_t(h.pose_count) * h.views_per_pose) fail("view count");
    if (lib.poses().size() != h.pose_count || lib.directions().size() != h.views_per_pose) fail("record counts");

    // Query and grid from the input bytes (the fuzzer steers them as well as the library).
    std::array<std::uint8_t, silo::descriptor_turning_samples> query{};
    static std::array<std::uint8_t, silo::chamfer_grid_bytes> grid;
    for (std::size_t i = 0; i < query.size(); ++i) query[i] = data[(i * 7919u) % size];
    for (std::size_t i = 0; i < grid.size(); ++i) grid[i] = data[(i * 31u + 17u) % size];
    static std::array<std::uint8_t, silo::chamfer_grid_bytes> full;
    full.fill(255);

    constexpr std::size_t batch = 256;
    std::array<std::uint16_t, batch> sad{}, chamfer{}, self{}, top{};
    constexpr unsigned max_sad = silo::descriptor_turning_samples * 255u;
    constexpr unsigned max_chamfer = silo::descriptor_border_points * 255u;
    for (std::size_t v0 = 0; v0 < views.size(); v0 += batch) {
        const std::size_t n = std::min(batch, views.size() - v0);
        const silo::silhouette_descriptor* run = views.data() + v0;
        silo::turning_sad_batch(run, n, query.data(), sad.data());
        silo::border_chamfer_batch(run, n, grid.data(), chamfer.data());
        silo::turning_sad_batch(run, n, run[0].turning, self.data());
        silo::border_chamfer_batch(run, n, full.data(), top.data());
        for (std::size_t k = 0; k < n; ++k) {
            if (sad[k] > max_sad) fail("turning SAD over 128 x 255", v0 + k);
            if (chamfer[k] > max_chamfer) fail("border chamfer over 56 x 255", v0 + k);
            if (self[k] > max_sad) fail("turning SAD over 128 x 255 (self query)", v0 + k);
            if (top[k] != max_chamfer) fail("chamfer over an all-255 grid is not 56 x 255", v0 + k);
            const std::size_t v = v0 + k;
            if (lib.pose_of_view(v) >= h.pose_count) fail("pose_of_view past pose_count", v);
            const silo::view_direction& d = lib.direction_of_view(v);
            if (&d < lib.directions().data() || &d >= lib.directions().data() + lib.directions().size())
                fail("direction_of_view outside VDIR", v);
        }
        if (self[0] != 0) fail("a view against its own turning trace does not score 0", v0);
    }
}

void check_neighbours(const silo::pose_library_view& lib, const std::uint8_t* data, std::size_t size) {
    const silo::pose_neighbour_table& t = lib.neighbours();
    if (t.empty()) return;
    const std::uint32_t poses = lib.header().pose_count;
    if (t.pose_count() != poses) fail("NBRS pose_count differs from the library's");
    for (std::size_t p = 0; p < poses; ++p) {
        const auto row = t.of(p);
        if (row.size() > t.max_neighbours()) fail("NBRS row over max_neighbours", p);
        for (const std::uint32_t q : row)
            if (q >= poses || q == p) fail("NBRS index out of range or self", p);
    }
    // Pool A from a few seeds (views named by the input's bytes), into a buffer sized by the contract.
    silo::restricted_lookup_options ro;
    ro.enabled = true;
    ro.azimuth_steps = 1 + data[size / 3] % 3;
    constexpr std::size_t seeds_n = 8;
    std::vector<std::byte> storage(silo::restricted_lookup_storage_bytes(lib.views().size(), seeds_n, t.max_neighbours(), ro));
    silo::restricted_lookup rl;
    if (!rl.init(lib, seeds_n, storage, ro)) fail("restricted_lookup::init refused a valid library");
    std::uint32_t seeds[seeds_n];
    for (std::size_t i = 0; i < seeds_n; ++i) {
        std::uint32_t v = 0;
        for (std::size_t b = 0; b < 4; ++b) v = (v << 8) | data[(i * 4 + b) * 2654435761u % size];
        seeds[i] = static_cast<std::uint32_t>(v % (lib.views().size() + 2)); // sometimes past the end: ignored
    }
    for (int rep = 0; rep < 2; ++rep) { // twice: the marks must have been cleared
        const auto pool = rl.pool_of({seeds, seeds_n});
        std::uint64_t end = 0, total = 0;
        for (const silo::view_range& r : pool) {
            if (r.count == 0 || r.first < end) fail("pool A runs not ascending or empty");
            end = std::uint64_t(r.first) + r.count;
            if (end > lib.views().size()) fail("pool A run past the last view");
            total += r.count;
        }
        if (total != rl.last_pool_views()) fail("pool A view count differs from its runs");
    }
}

// A mutated file almost always fails a CRC first; recomputing the CRCs (sections, table,
// header, in that order, wherever they lie inside the input) lets the mutation reach the
// later checks, the library and the scan.  False when the layout is too broken to try.
bool fix_crcs(unsigned char* p, std::size_t size) {
    namespace L = silo::silo_file_layout;
    using silo::detail::load_u32;
    using silo::detail::load_u64;
    if (size < L::header_bytes) return false;
    const std::uint64_t table = load_u64(p + L::off_table_offset);
    const std::uint64_t n = load_u32(p + L::off_section_count);
    if (n > L::max_sections || table > size || n * L::section_entry_bytes > size - table) return false;
    auto store = [](unsigned char* q, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) q[i] = static_cast<unsigned char>(v >> (8 * i));
    };
    for (std::uint64_t i = 0; i < n; ++i) {
        unsigned char* e = p + table + i * L::section_entry_bytes;
        const std::uint64_t off = load_u64(e + L::entry_offset), sz = load_u64(e + L::entry_size);
        if (off <= size && sz <= size - off) store(e + L::entry_crc, silo::crc32(p + off, static_cast<std::size_t>(sz)));
    }
    store(p + L::off_table_crc, silo::crc32(p + table, static_cast<std::size_t>(n * L::section_entry_bytes)));
    store(p + L::off_header_crc, silo::crc32(p, L::off_header_crc));
    return true;
}

bool is_checksum_failure(silo::silo_file_status s) {
    return s == silo::silo_file_status::header_corrupt || s == silo::silo_file_status::table_corrupt ||
           s == silo::silo_file_status::section_corrupt;
}

void run_one(const unsigned char* bytes, std::size_t size, const std::uint8_t* data, bool crcs_fixed);

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const aligned_copy in(data, size);
    run_one(in.bytes, size, data, false);
    return 0;
}

namespace {

void run_one(const unsigned char* bytes, std::size_t size, const std::uint8_t* data, bool crcs_fixed) {
    silo::silo_file_view file;
    const silo::silo_file_error e = silo::silo_file_view::open(bytes, size, file);
    if (e) {
        if (!file.empty()) fail("rejected file left a view");
        if (!e.message || !*e.message) fail("rejection without a message");
        if (e.offset > size) fail("rejection offset past the end of the input", e.offset);
        if (!crcs_fixed && is_checksum_failure(e.status)) {
            const aligned_copy fixed(bytes, size);
            if (fix_crcs(fixed.bytes, size)) run_one(fixed.bytes, size, data, true);
        }
        return;
    }
    check_sections(file, size);

    // Write back and validate again; writing the re-read file must give the same bytes.
    const std::uint32_t alignment = silo::detail::load_u32(bytes + silo::silo_file_layout::off_alignment);
    const std::vector<unsigned char> written = write_back(file, alignment);
    const aligned_copy again(written.data(), written.size());
    silo::silo_file_view file2;
    if (const silo::silo_file_error e2 = silo::silo_file_view::open(again.bytes, again.size, file2)) {
        std::fprintf(stderr, "written file rejected at byte %llu: %s\n", static_cast<unsigned long long>(e2.offset),
                     e2.message);
        fail("written file does not validate");
    }
    require_same_sections(file, file2);
    if (write_back(file2, alignment) != written) fail("writing the written file again gives other bytes");

    silo::pose_library_view lib;
    if (const silo::library_error le = silo::pose_library_view::open(file, lib)) {
        if (!lib.empty()) fail("rejected library left a view");
        silo::pose_library_view lib2;
        if (!silo::pose_library_view::open(file2, lib2)) fail("written library accepted, original rejected");
        return;
    }
    silo::pose_library_view lib2;
    if (silo::pose_library_view::open(file2, lib2)) fail("original library accepted, written one rejected");
    scan_library(lib, data, size);
    check_neighbours(lib, data, size);
}

} // namespace
