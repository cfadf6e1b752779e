// silo/base/crc32.hpp - CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320),
// the checksum of zlib, PNG and GLB, so any tool can verify a .silo section.
//
// Table-driven, one byte per step; the table is built at compile time.  The
// running form (crc32_update) lets a writer checksum data as it streams.
//   crc32("123456789") == 0xCBF43926 (the standard check value).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace silo {
namespace detail {

constexpr std::array<std::uint32_t, 256> make_crc32_table() noexcept {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
        std::uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
        t[i] = c;
    }
    return t;
}

inline constexpr std::array<std::uint32_t, 256> crc32_table = make_crc32_table();

} // namespace detail

/// Continue a CRC over `size` more bytes.  Start with crc = 0.
constexpr std::uint32_t crc32_update(std::uint32_t crc, const unsigned char* data, std::size_t size) noexcept {
    crc = ~crc;
    for (std::size_t i = 0; i < size; ++i) crc = detail::crc32_table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
    return ~crc;
}

/// CRC-32 of a byte range.
inline std::uint32_t crc32(const void* data, std::size_t size) noexcept {
    return crc32_update(0, static_cast<const unsigned char*>(data), size);
}

} // namespace silo
