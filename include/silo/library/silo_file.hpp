// silo/library/silo_file.hpp - the .silo container, read in place.
//
// A .silo file is a little-endian container: a 64-byte header, a section
// table, and sections aligned (default 64 bytes) so that typed arrays can be
// used straight from read-only memory (an mmap'd file, flash) with no copy
// and no allocation.  Byte-level specification: docs/silo-file-format.md.
//
//   silo_file_view::open(bytes, size, view) -> silo_file_error
//
// validates EVERYTHING before a view is handed out: magic, version, header
// and table CRC-32s, the file size (catches truncation), every section's
// bounds (overflow-safe), alignment, ascending non-overlapping order, unique
// tags, count x stride within size, zero padding, and each section's CRC-32.  After that
// no accessor can read out of bounds.  Cost: one pass over the bytes (CRC).
//
// Errors are a status code, the byte offset of the problem and a static
// message; nothing here allocates or throws.
#pragma once

#include "silo/base/crc32.hpp"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>

namespace silo {

/// Four-character section tag, stored as a little-endian u32 ('P','O','S','E' -> "POSE" in a hex dump).
constexpr std::uint32_t silo_tag(const char (&s)[5]) noexcept {
    return std::uint32_t(std::uint8_t(s[0])) | (std::uint32_t(std::uint8_t(s[1])) << 8) |
           (std::uint32_t(std::uint8_t(s[2])) << 16) | (std::uint32_t(std::uint8_t(s[3])) << 24);
}

namespace silo_file_layout {
/// "\x89SILO\r\n\x1A": the high byte catches 7-bit transfers, CR LF catches newline translation,
/// ^Z stops `type` on Windows (the PNG trick).
inline constexpr unsigned char magic[8] = {0x89, 'S', 'I', 'L', 'O', '\r', '\n', 0x1A};
inline constexpr std::uint16_t version_major = 1;
inline constexpr std::uint16_t version_minor = 0;
inline constexpr std::size_t header_bytes = 64;
inline constexpr std::size_t section_entry_bytes = 32;
inline constexpr std::uint32_t max_sections = 1024;
inline constexpr std::uint32_t default_alignment = 64;

// Header field offsets (see docs/silo-file-format.md).
inline constexpr std::size_t off_magic = 0;
inline constexpr std::size_t off_version_major = 8;
inline constexpr std::size_t off_version_minor = 10;
inline constexpr std::size_t off_header_bytes = 12;
inline constexpr std::size_t off_file_bytes = 16;
inline constexpr std::size_t off_table_offset = 24;
inline constexpr std::size_t off_section_count = 32;
inline constexpr std::size_t off_table_crc = 36;
inline constexpr std::size_t off_flags = 40;
inline constexpr std::size_t off_alignment = 44;
inline constexpr std::size_t off_header_crc = 60; ///< CRC-32 of bytes [0, 60)

// Section entry field offsets.
inline constexpr std::size_t entry_tag = 0;
inline constexpr std::size_t entry_crc = 4;
inline constexpr std::size_t entry_offset = 8;
inline constexpr std::size_t entry_size = 16;
inline constexpr std::size_t entry_count = 24;
inline constexpr std::size_t entry_stride = 28;
} // namespace silo_file_layout

enum class silo_file_status : std::uint8_t {
    ok = 0,
    too_small,           ///< shorter than the header
    bad_magic,           ///< not a .silo file
    unsupported_version, ///< a major version this reader does not know
    header_corrupt,      ///< header CRC mismatch or a bad header field
    truncated,           ///< file shorter than the size the header declares
    size_mismatch,       ///< file longer than declared (trailing bytes)
    table_out_of_bounds, ///< section table outside the file
    table_corrupt,       ///< section table CRC mismatch
    too_many_sections,
    section_out_of_bounds,
    section_misaligned,
    section_overlap,     ///< sections not in ascending, non-overlapping order
    duplicate_section,
    bad_count,           ///< count x stride larger than the section
    section_corrupt,     ///< section CRC mismatch
    bad_padding,         ///< non-zero bytes between sections (so that every byte of a file is checked)
};

struct silo_file_error {
    silo_file_status status = silo_file_status::ok;
    std::uint64_t offset = 0;      ///< byte offset of the offending field or data
    const char* message = "ok";    ///< static text
    explicit operator bool() const noexcept { return status != silo_file_status::ok; }
};

namespace detail {
inline std::uint16_t load_u16(const unsigned char* p) noexcept {
    return std::uint16_t(p[0] | (p[1] << 8));
}
inline std::uint32_t load_u32(const unsigned char* p) noexcept {
    return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}
inline std::uint64_t load_u64(const unsigned char* p) noexcept {
    return std::uint64_t(load_u32(p)) | (std::uint64_t(load_u32(p + 4)) << 32);
}
} // namespace detail

/// One validated section: a read-only byte range plus its element count and stride.
struct silo_section {
    std::uint32_t tag = 0;
    const unsigned char* data = nullptr;
    std::uint64_t size = 0;
    std::uint32_t count = 0;  ///< number of records (meaning set by the section type)
    std::uint32_t stride = 0; ///< bytes per record, 0 for unstructured sections
    std::uint64_t offset = 0; ///< position in the file

    explicit operator bool() const noexcept { return data != nullptr; }

    /// The section as `count` records of T, in place.  Empty when T's size is not the
    /// stride or the data is not aligned for T.  Needs a little-endian host (the file is LE).
    template <class T>
    std::span<const T> as() const noexcept {
        static_assert(std::endian::native == std::endian::little, "in-place typed access needs a little-endian host");
        if (!data || stride != sizeof(T)) return {};
        if (reinterpret_cast<std::uintptr_t>(data) % alignof(T) != 0) return {};
        return {reinterpret_cast<const T*>(data), count};
    }
    std::span<const unsigned char> bytes() const noexcept { return {data, static_cast<std::size_t>(size)}; }
};

/// A validated .silo file in memory it does not own.  Cheap to copy.
class silo_file_view {
public:
    silo_file_view() = default;

    /// Validate `size` bytes at `data` and, on success, make `out` view them.
    /// `out` is left empty on failure.  The memory must outlive the view.
    static silo_file_error open(const void* data, std::size_t size, silo_file_view& out) noexcept {
        namespace L = silo_file_layout;
        using detail::load_u16;
        using detail::load_u32;
        using detail::load_u64;
        out = silo_file_view{};
        const auto* p = static_cast<const unsigned char*>(data);
        if (!p || size < L::header_bytes) return {silo_file_status::too_small, 0, "file is shorter than the 64-byte header"};
        if (std::memcmp(p, L::magic, sizeof L::magic) != 0)
            return {silo_file_status::bad_magic, 0, "not a .silo file (bad magic)"};
        if (load_u16(p + L::off_version_major) != L::version_major)
            return {silo_file_status::unsupported_version, L::off_version_major, "unsupported .silo major version"};
        if (crc32(p, L::off_header_crc) != load_u32(p + L::off_header_crc))
            return {silo_file_status::header_corrupt, L::off_header_crc, "header checksum mismatch"};
        if (load_u32(p + L::off_header_bytes) != L::header_bytes)
            return {silo_file_status::header_corrupt, L::off_header_bytes, "unexpected header size"};
        const std::uint32_t align = load_u32(p + L::off_alignment);
        if (align < 8 || align > 4096 || (align & (align - 1)) != 0)
            return {silo_file_status::header_corrupt, L::off_alignment, "section alignment must be a power of two in 8..4096"};
        const std::uint64_t file_bytes = load_u64(p + L::off_file_bytes);
        if (file_bytes > size) return {silo_file_status::truncated, L::off_file_bytes, "file is truncated (shorter than its header says)"};
        if (file_bytes < size) return {silo_file_status::size_mismatch, file_bytes, "file has bytes after its declared end"};
        const std::uint32_t n = load_u32(p + L::off_section_count);
        if (n > L::max_sections) return {silo_file_status::too_many_sections, L::off_section_count, "too many sections"};
        const std::uint64_t table = load_u64(p + L::off_table_offset);
        const std::uint64_t table_bytes = std::uint64_t(n) * L::section_entry_bytes;
        if (table < L::header_bytes || table % 8 != 0 || table > file_bytes || table_bytes > file_bytes - table)
            return {silo_file_status::table_out_of_bounds, L::off_table_offset, "section table outside the file"};
        if (crc32(p + table, static_cast<std::size_t>(table_bytes)) != load_u32(p + L::off_table_crc))
            return {silo_file_status::table_corrupt, table, "section table checksum mismatch"};
        std::uint64_t prev_end = table + table_bytes;
        for (std::uint32_t i = 0; i < n; ++i) {
            const unsigned char* e = p + table + std::uint64_t(i) * L::section_entry_bytes;
            const std::uint64_t eoff = table + std::uint64_t(i) * L::section_entry_bytes;
            const std::uint64_t off = load_u64(e + L::entry_offset);
            const std::uint64_t sz = load_u64(e + L::entry_size);
            if (off > file_bytes || sz > file_bytes - off)
                return {silo_file_status::section_out_of_bounds, eoff + L::entry_offset, "section outside the file"};
            if (off % align != 0) return {silo_file_status::section_misaligned, eoff + L::entry_offset, "section not aligned"};
            if (off < prev_end)
                return {silo_file_status::section_overlap, eoff + L::entry_offset, "sections overlap or are out of order"};
            for (std::uint64_t b = prev_end; b < off; ++b)
                if (p[b] != 0) return {silo_file_status::bad_padding, b, "non-zero padding between sections"};
            prev_end = off + sz;
            const std::uint32_t tag = load_u32(e + L::entry_tag);
            for (std::uint32_t k = 0; k < i; ++k)
                if (load_u32(p + table + std::uint64_t(k) * L::section_entry_bytes + L::entry_tag) == tag)
                    return {silo_file_status::duplicate_section, eoff, "two sections with one tag"};
            const std::uint64_t count = load_u32(e + L::entry_count);
            const std::uint64_t stride = load_u32(e + L::entry_stride);
            if (count * stride > sz) return {silo_file_status::bad_count, eoff + L::entry_count, "count x stride exceeds the section size"};
            if (crc32(p + off, static_cast<std::size_t>(sz)) != load_u32(e + L::entry_crc))
                return {silo_file_status::section_corrupt, off, "section checksum mismatch"};
        }
        for (std::uint64_t b = prev_end; b < file_bytes; ++b)
            if (p[b] != 0) return {silo_file_status::bad_padding, b, "bytes after the last section"};
        for (std::size_t b = 48; b < L::off_header_crc; ++b)
            if (p[b] != 0) return {silo_file_status::header_corrupt, b, "reserved header bytes must be zero"};
        out.data_ = p;
        out.size_ = size;
        out.table_ = table;
        out.count_ = n;
        return {};
    }

    bool empty() const noexcept { return data_ == nullptr; }
    std::uint32_t section_count() const noexcept { return count_; }
    std::size_t size_bytes() const noexcept { return size_; }
    std::uint16_t version_minor() const noexcept {
        return data_ ? detail::load_u16(data_ + silo_file_layout::off_version_minor) : 0;
    }

    /// Section i in table order (i < section_count()).
    silo_section section(std::uint32_t i) const noexcept {
        namespace L = silo_file_layout;
        if (!data_ || i >= count_) return {};
        const unsigned char* e = data_ + table_ + std::uint64_t(i) * L::section_entry_bytes;
        silo_section s;
        s.tag = detail::load_u32(e + L::entry_tag);
        s.offset = detail::load_u64(e + L::entry_offset);
        s.size = detail::load_u64(e + L::entry_size);
        s.count = detail::load_u32(e + L::entry_count);
        s.stride = detail::load_u32(e + L::entry_stride);
        s.data = data_ + s.offset;
        return s;
    }

    /// The section with `tag`, or an empty section.
    silo_section find(std::uint32_t tag) const noexcept {
        for (std::uint32_t i = 0; i < count_; ++i) {
            silo_section s = section(i);
            if (s.tag == tag) return s;
        }
        return {};
    }

private:
    const unsigned char* data_ = nullptr;
    std::size_t size_ = 0;
    std::uint64_t table_ = 0;
    std::uint32_t count_ = 0;
};

} // namespace silo
