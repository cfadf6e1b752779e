// silo/library/scan_kernels.hpp - the two inner loops of a library scan, over
// runs of stored views (paper §2.2: turning-angle distance and one-way chamfer).
//
// What:
//   * turning_sad_batch: for each view, the sum of absolute differences of its
//     128 quantised turning samples and the query's (turning_distance_q() times
//     128 / step), as a 16-bit integer (max 128 * 255 = 32640);
//   * border_chamfer_batch: for each view, the sum over its 56 border points of
//     a 256 x 256 byte grid at (x + 128, y + 128): with the grid holding the
//     distance transform of the observed border in the same normalised units
//     (1/200 of the silhouette height), this is Eq. 1's one-way chamfer from the
//     library border into the observation (max 56 * 255 = 14280).
// Both write plain integers so ranks can be taken by counting (lookup.hpp).
// Variants: *_portable are the reference loops (any compiler, any CPU); on
//   x86-64 with gcc or clang, *_avx2 and *_avx512bw are compiled for those
//   instruction sets with __attribute__((target)) - no -march flag, so the
//   build stays portable - and the public names pick one at run time from a
//   one-time CPU check (scan_isa_active()).  All variants give bit-identical
//   results (integer sums; tests/library/scan_kernels_test.cpp checks it).
//   Chosen by measurement (silo-bench --stage scan, BENCHMARKS.md): turning SAD
//   uses _mm256_sad_epu8 (the AVX-512BW variant is kept, tested and measured,
//   but was no faster); the chamfer stays scalar (an unrolled 4-points-per-load
//   loop) on every CPU because AVX2 gathers measured slower.
// Input -> output: `count` consecutive descriptors -> `count` uint16 scores.
// Memory: none.  Complexity: O(count * 128) and O(count * 56) byte operations.
// Errors: none (the caller checks sizes).
#pragma once

#include "silo/features/silhouette_descriptor.hpp"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define SILO_SCAN_X86 1
#include <immintrin.h>
#else
#define SILO_SCAN_X86 0
#endif

namespace silo {

inline constexpr std::size_t chamfer_grid_side = 256;
inline constexpr std::size_t chamfer_grid_bytes = chamfer_grid_side * chamfer_grid_side;

/// Instruction sets the kernels have variants for, slowest first.
enum class scan_isa : std::uint8_t { portable = 0, avx2, avx512bw };

constexpr const char* to_string(scan_isa i) noexcept {
    switch (i) {
    case scan_isa::portable: return "portable";
    case scan_isa::avx2: return "avx2";
    case scan_isa::avx512bw: return "avx512bw";
    }
    return "unknown";
}

/// Portable reference: turning SAD of each view against `query` (128 bytes).
inline void turning_sad_batch_portable(const silhouette_descriptor* views, std::size_t count, const std::uint8_t* query,
                                       std::uint16_t* out) noexcept {
    for (std::size_t v = 0; v < count; ++v) {
        const std::uint8_t* t = views[v].turning;
        unsigned sum = 0;
        for (std::size_t i = 0; i < descriptor_turning_samples; ++i)
            sum += static_cast<unsigned>(t[i] > query[i] ? t[i] - query[i] : query[i] - t[i]);
        out[v] = static_cast<std::uint16_t>(sum);
    }
}

/// Portable reference: sum of grid[(y + 128) * 256 + (x + 128)] over each view's border points.
inline void border_chamfer_batch_portable(const silhouette_descriptor* views, std::size_t count, const std::uint8_t* grid,
                                          std::uint16_t* out) noexcept {
    for (std::size_t v = 0; v < count; ++v) {
        const auto& b = views[v].border;
        unsigned sum = 0;
        for (std::size_t i = 0; i < descriptor_border_points; ++i) {
            const unsigned x = static_cast<unsigned>(static_cast<int>(b[i][0]) + 128);
            const unsigned y = static_cast<unsigned>(static_cast<int>(b[i][1]) + 128);
            sum += grid[y * chamfer_grid_side + x];
        }
        out[v] = static_cast<std::uint16_t>(sum);
    }
}

/// Scalar chamfer with the address arithmetic done on 4 points (8 bytes) at once: a point's
/// bytes (x, y) read as a little-endian uint16 are x | y << 8, and (y + 128) * 256 + (x + 128)
/// is that value XOR 0x8080 (adding 128 to a two's-complement byte flips its top bit).
/// Any CPU; the fastest chamfer measured (BENCHMARKS.md), so every ISA dispatches to it.
inline void border_chamfer_batch_scalar(const silhouette_descriptor* views, std::size_t count, const std::uint8_t* grid,
                                        std::uint16_t* out) noexcept {
    static_assert(descriptor_border_points % 4 == 0);
    if constexpr (std::endian::native != std::endian::little) { // the XOR trick assumes little-endian
        border_chamfer_batch_portable(views, count, grid, out);
        return;
    }
    for (std::size_t v = 0; v < count; ++v) {
        const unsigned char* b = reinterpret_cast<const unsigned char*>(views[v].border);
        unsigned s0 = 0, s1 = 0;
        for (std::size_t i = 0; i < descriptor_border_points * 2; i += 8) {
            std::uint64_t w;
            std::memcpy(&w, b + i, 8);
            w ^= 0x8080808080808080ull;
            s0 += grid[w & 0xFFFF];
            s1 += grid[(w >> 16) & 0xFFFF];
            s0 += grid[(w >> 32) & 0xFFFF];
            s1 += grid[w >> 48];
        }
        out[v] = static_cast<std::uint16_t>(s0 + s1);
    }
}

#if SILO_SCAN_X86

namespace detail {
// One view's turning SAD as 4 partial sums (64-bit lanes, each < 8161).  Helpers, not lambdas:
// a lambda does not inherit its enclosing function's target attribute.
__attribute__((target("avx2"), always_inline)) inline __m256i sad_lanes_avx2(const std::uint8_t* t, __m256i q0, __m256i q1,
                                                                           __m256i q2, __m256i q3) noexcept {
    const auto* p = reinterpret_cast<const __m256i*>(t);
    const __m256i a = _mm256_sad_epu8(_mm256_loadu_si256(p + 0), q0);
    const __m256i b = _mm256_sad_epu8(_mm256_loadu_si256(p + 1), q1);
    const __m256i c = _mm256_sad_epu8(_mm256_loadu_si256(p + 2), q2);
    const __m256i e = _mm256_sad_epu8(_mm256_loadu_si256(p + 3), q3);
    return _mm256_add_epi64(_mm256_add_epi64(a, b), _mm256_add_epi64(c, e));
}
// The same as 8 partial sums (each < 4081).
__attribute__((target("avx512bw"), always_inline)) inline __m512i sad_lanes_avx512(const std::uint8_t* t, __m512i q0,
                                                                                 __m512i q1) noexcept {
    return _mm512_add_epi64(_mm512_sad_epu8(_mm512_loadu_si512(t), q0), _mm512_sad_epu8(_mm512_loadu_si512(t + 64), q1));
}
} // namespace detail

/// AVX2: four _mm256_sad_epu8 per view; four views' lane sums packed into 16-bit fields
/// (each lane < 2^13) so one horizontal reduction yields four scores.
__attribute__((target("avx2"))) inline void turning_sad_batch_avx2(const silhouette_descriptor* views, std::size_t count,
                                                                  const std::uint8_t* query, std::uint16_t* out) noexcept {
    const __m256i q0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query));
    const __m256i q1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query + 32));
    const __m256i q2 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query + 64));
    const __m256i q3 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query + 96));
    std::size_t v = 0;
    for (; v + 4 <= count; v += 4) {
        const __m256i s0 = detail::sad_lanes_avx2(views[v].turning, q0, q1, q2, q3);
        const __m256i s1 = detail::sad_lanes_avx2(views[v + 1].turning, q0, q1, q2, q3);
        const __m256i s2 = detail::sad_lanes_avx2(views[v + 2].turning, q0, q1, q2, q3);
        const __m256i s3 = detail::sad_lanes_avx2(views[v + 3].turning, q0, q1, q2, q3);
        const __m256i s = _mm256_or_si256(_mm256_or_si256(s0, _mm256_slli_epi64(s1, 16)),
                                          _mm256_or_si256(_mm256_slli_epi64(s2, 32), _mm256_slli_epi64(s3, 48)));
        __m128i h = _mm_add_epi16(_mm256_castsi256_si128(s), _mm256_extracti128_si256(s, 1));
        h = _mm_add_epi16(h, _mm_unpackhi_epi64(h, h)); // totals < 32641: no 16-bit overflow
        _mm_storel_epi64(reinterpret_cast<__m128i*>(out + v), h);
    }
    for (; v < count; ++v) {
        const __m256i s = detail::sad_lanes_avx2(views[v].turning, q0, q1, q2, q3);
        __m128i h = _mm_add_epi64(_mm256_castsi256_si128(s), _mm256_extracti128_si256(s, 1));
        h = _mm_add_epi64(h, _mm_unpackhi_epi64(h, h));
        out[v] = static_cast<std::uint16_t>(_mm_cvtsi128_si32(h));
    }
}

/// AVX-512BW: two _mm512_sad_epu8 per view, four views packed as in the AVX2 variant.
__attribute__((target("avx512bw"))) inline void turning_sad_batch_avx512bw(const silhouette_descriptor* views,
                                                                          std::size_t count, const std::uint8_t* query,
                                                                          std::uint16_t* out) noexcept {
    const __m512i q0 = _mm512_loadu_si512(query);
    const __m512i q1 = _mm512_loadu_si512(query + 64);
    std::size_t v = 0;
    for (; v + 4 <= count; v += 4) {
        const __m512i s0 = detail::sad_lanes_avx512(views[v].turning, q0, q1);
        const __m512i s1 = detail::sad_lanes_avx512(views[v + 1].turning, q0, q1);
        const __m512i s2 = detail::sad_lanes_avx512(views[v + 2].turning, q0, q1);
        const __m512i s3 = detail::sad_lanes_avx512(views[v + 3].turning, q0, q1);
        // Byte shifts within 128-bit lanes: only bytes 0-1 and 8-9 of a lane are nonzero, so
        // nothing crosses a 64-bit half (and gcc 12 warns on _mm512_slli_epi64's undefined operand).
        const __m512i s = _mm512_or_si512(_mm512_or_si512(s0, _mm512_bslli_epi128(s1, 2)),
                                          _mm512_or_si512(_mm512_bslli_epi128(s2, 4), _mm512_bslli_epi128(s3, 6)));
        // maskz extracts, not _mm512_castsi512_si256 / _mm512_extracti64x4_epi64: gcc 12 warns
        // (-Wmaybe-uninitialized) on the undefined operand those expand to.
        const __m256i r = _mm256_add_epi16(_mm512_maskz_extracti64x4_epi64(0xFF, s, 0), _mm512_maskz_extracti64x4_epi64(0xFF, s, 1));
        __m128i h = _mm_add_epi16(_mm256_castsi256_si128(r), _mm256_extracti128_si256(r, 1));
        h = _mm_add_epi16(h, _mm_unpackhi_epi64(h, h));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(out + v), h);
    }
    if (v < count) turning_sad_batch_avx2(views + v, count - v, query, out + v); // 0-3 views left
}

/// AVX2 gathers for the chamfer: 8 points per vpgatherdd.  Kept for measurement only (it is
/// slower than border_chamfer_batch_scalar on the machines measured, BENCHMARKS.md).  A
/// 32-bit gather reads 4 bytes, so indices past chamfer_grid_bytes - 4 are masked out of the
/// gather and added by scalar loads: the grid is exactly 64 KB and must not be overread.
__attribute__((target("avx2"))) inline void border_chamfer_batch_avx2(const silhouette_descriptor* views, std::size_t count,
                                                                     const std::uint8_t* grid, std::uint16_t* out) noexcept {
    static_assert(descriptor_border_points % 8 == 0);
    const __m256i flip = _mm256_set1_epi32(0x8080);
    const __m256i low = _mm256_set1_epi32(0xFF);
    const __m256i last_safe = _mm256_set1_epi32(static_cast<int>(chamfer_grid_bytes - 4));
    const int* base = reinterpret_cast<const int*>(grid);
    for (std::size_t v = 0; v < count; ++v) {
        const auto* b = reinterpret_cast<const unsigned char*>(views[v].border);
        __m256i acc = _mm256_setzero_si256();
        unsigned extra = 0;
        for (std::size_t i = 0; i < descriptor_border_points * 2; i += 16) {
            const __m128i raw = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + i));
            const __m256i idx = _mm256_xor_si256(_mm256_cvtepu16_epi32(raw), flip);
            const __m256i unsafe = _mm256_cmpgt_epi32(idx, last_safe);
            const __m256i g = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), base, idx,
                                                          _mm256_xor_si256(unsafe, _mm256_set1_epi32(-1)), 1);
            acc = _mm256_add_epi32(acc, _mm256_and_si256(g, low));
            if (const int m = _mm256_movemask_ps(_mm256_castsi256_ps(unsafe))) [[unlikely]] {
                alignas(32) std::uint32_t ix[8];
                _mm256_store_si256(reinterpret_cast<__m256i*>(ix), idx);
                for (int k = 0; k < 8; ++k)
                    if (m & (1 << k)) extra += grid[ix[k]];
            }
        }
        __m128i h = _mm_add_epi32(_mm256_castsi256_si128(acc), _mm256_extracti128_si256(acc, 1));
        h = _mm_add_epi32(h, _mm_unpackhi_epi64(h, h));
        h = _mm_add_epi32(h, _mm_shuffle_epi32(h, 1));
        out[v] = static_cast<std::uint16_t>(static_cast<unsigned>(_mm_cvtsi128_si32(h)) + extra);
    }
}

#endif // SILO_SCAN_X86

/// The best instruction set this CPU and build support (checked with CPUID and the OS's
/// saved-state mask by __builtin_cpu_supports; portable elsewhere).
inline scan_isa scan_isa_detect() noexcept {
#if SILO_SCAN_X86
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512bw")) return scan_isa::avx512bw;
    if (__builtin_cpu_supports("avx2")) return scan_isa::avx2;
#endif
    return scan_isa::portable;
}

/// The ISA the public kernels use: detected once (a function-local static), then cached.
inline scan_isa scan_isa_active() noexcept {
    static const scan_isa isa = scan_isa_detect();
    return isa;
}

/// Turning SAD with a given ISA (clamped to what the CPU supports): for tests and silo-bench.
/// avx512bw runs the AVX2 kernel: the 512-bit one measured no faster (BENCHMARKS.md), and
/// 512-bit instructions can lower the clock on some CPUs.
inline void turning_sad_batch_isa(scan_isa isa, const silhouette_descriptor* views, std::size_t count,
                                  const std::uint8_t* query, std::uint16_t* out) noexcept {
#if SILO_SCAN_X86
    if (isa > scan_isa_active()) isa = scan_isa_active();
    if (isa >= scan_isa::avx2) return turning_sad_batch_avx2(views, count, query, out);
#else
    (void)isa;
#endif
    turning_sad_batch_portable(views, count, query, out);
}

/// Border chamfer with a given ISA: the unrolled scalar loop for every ISA (gathers lose, see above).
inline void border_chamfer_batch_isa(scan_isa isa, const silhouette_descriptor* views, std::size_t count,
                                     const std::uint8_t* grid, std::uint16_t* out) noexcept {
    (void)isa;
    border_chamfer_batch_scalar(views, count, grid, out);
}

/// Names of the variants the public kernels run on this CPU (for reports such as silo-bench's).
inline const char* turning_sad_variant() noexcept {
    return scan_isa_active() >= scan_isa::avx2 ? "avx2" : "portable";
}
inline const char* border_chamfer_variant() noexcept { return "scalar"; }

/// Turning SAD of each view against `query` (128 bytes): the fastest variant for this CPU.
inline void turning_sad_batch(const silhouette_descriptor* views, std::size_t count, const std::uint8_t* query,
                              std::uint16_t* out) noexcept {
    turning_sad_batch_isa(scan_isa_active(), views, count, query, out);
}

/// Sum of grid[(y + 128) * 256 + (x + 128)] over each view's border points: the fastest variant.
inline void border_chamfer_batch(const silhouette_descriptor* views, std::size_t count, const std::uint8_t* grid,
                                 std::uint16_t* out) noexcept {
    border_chamfer_batch_isa(scan_isa_active(), views, count, grid, out);
}

/// Views per block of scan_scores_batch: 256 x 248 bytes = 62 KB, which stays in L2 (beside the
/// 64 KB grid) between the two kernels, so each descriptor comes from memory once.
inline constexpr std::size_t scan_block_views = 256;

/// Both scores of each view, block by block (cache-aware: one pass over memory instead of two).
/// @param[out] out_turning, out_chamfer  `count` scores each, as turning_sad_batch / border_chamfer_batch
inline void scan_scores_batch(const silhouette_descriptor* views, std::size_t count, const std::uint8_t* query,
                              const std::uint8_t* grid, std::uint16_t* out_turning, std::uint16_t* out_chamfer) noexcept {
    for (std::size_t b = 0; b < count; b += scan_block_views) {
        const std::size_t n = count - b < scan_block_views ? count - b : scan_block_views;
        turning_sad_batch(views + b, n, query, out_turning + b);
        border_chamfer_batch(views + b, n, grid, out_chamfer + b);
    }
}

} // namespace silo
