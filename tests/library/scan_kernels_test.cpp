// Scan kernels: every vectorised variant against the portable reference, bit for bit.
#include <doctest/doctest.h>

#include "silo/library/scan_kernels.hpp"

#include <cstdint>
#include <random>
#include <vector>

namespace {

// Random descriptors over the full byte range, plus extremes: turning 0 / 255 against a
// query of 255 / 0 (the largest SAD, 32640) and border points at the grid's far corner
// (index 65535: the gather variant must not read past the 64 KB grid).
std::vector<silo::silhouette_descriptor> random_views(std::size_t n, std::mt19937& rng) {
    std::vector<silo::silhouette_descriptor> v(n);
    for (std::size_t k = 0; k < n; ++k) {
        auto& d = v[k];
        for (auto& t : d.turning) t = static_cast<std::uint8_t>(rng());
        for (auto& b : d.border) {
            b[0] = static_cast<std::int8_t>(static_cast<int>(rng() % 256) - 128);
            b[1] = static_cast<std::int8_t>(static_cast<int>(rng() % 256) - 128);
        }
        if (k % 7 == 3)
            for (auto& t : d.turning) t = 255;
        if (k % 11 == 5)
            for (auto& b : d.border) b[0] = b[1] = 127;
        if (k % 13 == 6)
            for (std::size_t i = 0; i < silo::descriptor_border_points; i += 3) d.border[i][0] = d.border[i][1] = -128;
    }
    return v;
}

} // namespace

TEST_CASE("scan kernels: every variant equals the portable reference for counts 0..70") {
    std::mt19937 rng(20261213);
    const auto views = random_views(80, rng);
    std::vector<std::uint8_t> grid(silo::chamfer_grid_bytes);
    for (auto& g : grid) g = static_cast<std::uint8_t>(rng());
    grid.back() = 255; // the far corner is looked up by the k % 11 == 5 views
    std::uint8_t query[silo::descriptor_turning_samples];
    for (int round = 0; round < 3; ++round) {
        for (auto& q : query) q = round == 1 ? 0 : static_cast<std::uint8_t>(rng());
        for (std::size_t count = 0; count <= 70; ++count) {
            CAPTURE(count);
            CAPTURE(round);
            // Offset 1..3 so runs start at different positions (and alignments) in the buffer.
            const silo::silhouette_descriptor* v = views.data() + (count % 4);
            std::vector<std::uint16_t> ref_t(count + 1, 0xABCD), ref_c(count + 1, 0xABCD);
            silo::turning_sad_batch_portable(v, count, query, ref_t.data());
            silo::border_chamfer_batch_portable(v, count, grid.data(), ref_c.data());
            CHECK(ref_t[count] == 0xABCD); // nothing written past `count`
            auto check = [&](const char* name, auto fn, const std::vector<std::uint16_t>& ref, const std::uint8_t* arg) {
                CAPTURE(name);
                std::vector<std::uint16_t> out(count + 1, 0xABCD);
                fn(v, count, arg, out.data());
                CHECK(out == ref);
            };
            check("turning dispatch", silo::turning_sad_batch, ref_t, query);
            check("chamfer dispatch", silo::border_chamfer_batch, ref_c, grid.data());
            check("chamfer scalar", silo::border_chamfer_batch_scalar, ref_c, grid.data());
#if SILO_SCAN_X86
            if (silo::scan_isa_detect() >= silo::scan_isa::avx2) {
                check("turning avx2", silo::turning_sad_batch_avx2, ref_t, query);
                check("chamfer avx2 gather", silo::border_chamfer_batch_avx2, ref_c, grid.data());
            }
            if (silo::scan_isa_detect() >= silo::scan_isa::avx512bw)
                check("turning avx512bw", silo::turning_sad_batch_avx512bw, ref_t, query);
#endif
            std::vector<std::uint16_t> fused_t(count + 1, 0xABCD), fused_c(count + 1, 0xABCD);
            silo::scan_scores_batch(v, count, query, grid.data(), fused_t.data(), fused_c.data());
            CHECK(fused_t == ref_t);
            CHECK(fused_c == ref_c);
        }
    }
    MESSAGE("scan kernels: this CPU runs " << silo::to_string(silo::scan_isa_detect()));
}

TEST_CASE("scan kernels: the extremes give the largest scores exactly") {
    std::vector<silo::silhouette_descriptor> v(5);
    for (auto& d : v) {
        for (auto& t : d.turning) t = 255;
        for (auto& b : d.border) b[0] = b[1] = 127;
    }
    std::uint8_t query[silo::descriptor_turning_samples] = {};
    std::vector<std::uint8_t> grid(silo::chamfer_grid_bytes, 0);
    grid[silo::chamfer_grid_bytes - 1] = 255;
    std::vector<std::uint16_t> t(5), c(5);
    silo::scan_scores_batch(v.data(), v.size(), query, grid.data(), t.data(), c.data());
    for (std::size_t i = 0; i < 5; ++i) {
        CHECK(t[i] == 128 * 255);
        CHECK(c[i] == 56 * 255);
    }
}

TEST_CASE("scan kernels: the ISA picked once is one this CPU has") {
    CHECK(silo::scan_isa_active() == silo::scan_isa_detect());
    CHECK(silo::scan_isa_active() == silo::scan_isa_active());
}
