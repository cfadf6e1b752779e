// silo/contour/chain_code.hpp - Freeman chain code of a closed pixel contour.
//
// What: a closed 8-connected contour p0..p(L-1) is stored as its start pixel
//   plus L codes, code i being the step p(i) -> p(i+1) (the last one returns
//   to p0).  That is the compact form of a library silhouette border that the
//   paper samples the observed distance transform with (§2.2).
// Codes (Freeman's, with "up" meaning up on screen, i.e. dy = -1 in image
//   coordinates): 0 E (+1,0), 1 NE (+1,-1), 2 N (0,-1), 3 NW (-1,-1),
//   4 W (-1,0), 5 SW (-1,+1), 6 S (0,+1), 7 SE (+1,+1).  Increasing codes
//   turn COUNTERclockwise on screen; a clockwise trace mostly turns down.
// Input -> output: #L points -> #L codes (L == 1 gives no codes);
//   start + #L codes -> #L points.
// Complexity: O(L).  Memory: caller buffers only, no allocation.
// Errors: a chain_status: not_adjacent when two consecutive points are not
//   8-neighbours (the index is reported), capacity_exceeded when the output is
//   short (the full length is still reported).
#ifndef SILO_CONTOUR_CHAIN_CODE_HPP_INCLUDED
#define SILO_CONTOUR_CHAIN_CODE_HPP_INCLUDED

#include "silo/base/point.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

namespace silo {

enum class chain_status : std::uint8_t {
    ok = 0,
    not_adjacent,      ///< points[index] and the next point are not distinct 8-neighbours
    capacity_exceeded, ///< output shorter than `length`; the first ones were written
};

constexpr const char* to_string(chain_status s) noexcept {
    switch (s) {
    case chain_status::ok: return "ok";
    case chain_status::not_adjacent: return "not_adjacent";
    case chain_status::capacity_exceeded: return "capacity_exceeded";
    }
    return "unknown";
}

struct chain_result {
    chain_status status = chain_status::ok;
    std::size_t length = 0; ///< codes (encode) or points (decode) of the full result
    std::size_t index = 0;  ///< for not_adjacent: the point whose step is bad

    constexpr bool ok() const noexcept { return status == chain_status::ok; }
    constexpr explicit operator bool() const noexcept { return ok(); }
};

/// The step of a code (0..7; only the low 3 bits are used).
constexpr point2i chain_code_step(std::uint8_t code) noexcept {
    constexpr std::int32_t dx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
    constexpr std::int32_t dy[8] = {0, -1, -1, -1, 0, 1, 1, 1};
    return {dx[code & 7u], dy[code & 7u]};
}

/// The code of step (dx, dy), or -1 when it is not a single 8-neighbour step.
constexpr int chain_code_of(int dx, int dy) noexcept {
    // Indexed by (dy + 1) * 3 + (dx + 1); -1 marks the zero step.
    constexpr int table[9] = {3, 2, 1, 4, -1, 0, 5, 6, 7};
    if (dx < -1 || dx > 1 || dy < -1 || dy > 1) return -1;
    return table[(dy + 1) * 3 + (dx + 1)];
}

/// Encode a closed contour.
/// @param[in]  contour  #L points, consecutive (and last -> first) 8-adjacent
/// @param[out] codes    #capacity; receives min(L, capacity) codes (0 codes when L <= 1)
/// @return ok, not_adjacent (index = offending point, nothing more is written), capacity_exceeded
inline chain_result encode_chain_code(std::span<const point2i> contour, std::span<std::uint8_t> codes) noexcept {
    chain_result r{};
    const std::size_t n = contour.size();
    if (n <= 1) return r;
    for (std::size_t i = 0; i < n; ++i) {
        const point2i a = contour[i];
        const point2i b = contour[i + 1 == n ? 0 : i + 1];
        const int c = chain_code_of(b.x - a.x, b.y - a.y);
        if (c < 0) {
            r.status = chain_status::not_adjacent;
            r.index = i;
            r.length = i;
            return r;
        }
        if (i < codes.size()) codes[i] = static_cast<std::uint8_t>(c);
    }
    r.length = n;
    if (n > codes.size()) r.status = chain_status::capacity_exceeded;
    return r;
}

/// Decode a closed chain: points p0 = start, p(i+1) = p(i) + step(code i), for i < L - 1
/// (the last code, which returns to the start, gives no new point).
/// @param[in]  start   first point
/// @param[in]  codes   #L codes (L == 0 means the single point `start`)
/// @param[out] points  #capacity; receives min(max(L, 1), capacity) points
/// @return ok or capacity_exceeded (length = the full point count)
inline chain_result decode_chain_code(point2i start, std::span<const std::uint8_t> codes, std::span<point2i> points) noexcept {
    chain_result r{};
    const std::size_t n = codes.empty() ? 1u : codes.size();
    point2i p = start;
    for (std::size_t i = 0; i < n; ++i) {
        if (i < points.size()) points[i] = p;
        if (i < codes.size()) {
            const point2i s = chain_code_step(codes[i]);
            p.x += s.x;
            p.y += s.y;
        }
    }
    r.length = n;
    if (n > points.size()) r.status = chain_status::capacity_exceeded;
    return r;
}

/// True when the codes' steps sum to zero (the chain returns to its start).
constexpr bool is_closed_chain(std::span<const std::uint8_t> codes) noexcept {
    std::int64_t sx = 0, sy = 0;
    for (const std::uint8_t c : codes) {
        const point2i s = chain_code_step(c);
        sx += s.x;
        sy += s.y;
    }
    return sx == 0 && sy == 0;
}

/// Length of the chain's polygon: 1 per axis step, sqrt(2) per diagonal step.
inline float chain_code_perimeter(std::span<const std::uint8_t> codes) noexcept {
    std::size_t axis = 0, diag = 0;
    for (const std::uint8_t c : codes) ((c & 1u) ? diag : axis) += 1u;
    return static_cast<float>(static_cast<double>(axis) + std::sqrt(2.0) * static_cast<double>(diag));
}

} // namespace silo

#endif // SILO_CONTOUR_CHAIN_CODE_HPP_INCLUDED
