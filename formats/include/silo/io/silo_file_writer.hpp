// silo/io/silo_file_writer.hpp - build .silo containers, and map them back.
//
// silo_file_builder collects sections (tag, bytes, count, stride), then lays
// them out exactly as silo_file_view expects: header, section table, sections
// in insertion order at the chosen alignment, zero padding, CRC-32s.  It
// reports the size it will need first (required_bytes), so a caller can write
// into its own buffer (serialize_into), or get a vector (serialize), or write
// a file atomically (temporary file, then rename: a failed write leaves
// nothing half-written).  Byte-level spec: docs/silo-file-format.md.
//
// mapped_file maps a file read-only (mmap) so the core can use it in place.
#pragma once

#include "silo/library/pose_library.hpp"
#include "silo/library/silo_file.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

namespace silo::io {

class silo_file_builder {
public:
    /// Add a section; records are `count` x `stride` bytes at the start of `bytes`
    /// (stride 0 for unstructured data).  Tags must be unique.
    void add_section(std::uint32_t tag, std::span<const unsigned char> bytes, std::uint32_t count = 0,
                     std::uint32_t stride = 0);

    template <class T>
    void add_array(std::uint32_t tag, std::span<const T> items) {
        add_section(tag, {reinterpret_cast<const unsigned char*>(items.data()), items.size_bytes()},
                    static_cast<std::uint32_t>(items.size()), static_cast<std::uint32_t>(sizeof(T)));
    }

    void set_alignment(std::uint32_t a) noexcept { alignment_ = a; }
    void set_version_minor(std::uint16_t v) noexcept { minor_ = v; }
    std::size_t section_count() const noexcept { return sections_.size(); }

    /// Bytes the finished file takes.
    std::size_t required_bytes() const noexcept;
    /// Write the file into `out` (at least required_bytes()); returns bytes written or 0 if too small.
    std::size_t serialize_into(std::span<unsigned char> out) const noexcept;
    std::vector<unsigned char> serialize() const;
    /// Atomically write the file; false with `error` set on failure.
    bool write_file(const std::string& path, std::string& error) const;

private:
    struct section {
        std::uint32_t tag, count, stride;
        std::vector<unsigned char> bytes;
    };
    std::vector<section> sections_;
    std::uint32_t alignment_ = silo_file_layout::default_alignment;
    std::uint16_t minor_ = silo_file_layout::version_minor;
};

/// A read-only memory map of a whole file (RAII, move-only).
class mapped_file {
public:
    mapped_file() = default;
    mapped_file(const mapped_file&) = delete;
    mapped_file& operator=(const mapped_file&) = delete;
    mapped_file(mapped_file&& o) noexcept { swap(o); }
    mapped_file& operator=(mapped_file&& o) noexcept {
        if (this != &o) {
            close();
            swap(o);
        }
        return *this;
    }
    ~mapped_file() { close(); }

    /// Map `path`; false with `error` set on failure.  An empty file maps to an empty view.
    bool open(const std::string& path, std::string& error);
    void close() noexcept;
    const unsigned char* data() const noexcept { return data_; }
    std::size_t size() const noexcept { return size_; }

private:
    void swap(mapped_file& o) noexcept {
        std::swap(data_, o.data_);
        std::swap(size_, o.size_);
    }
    const unsigned char* data_ = nullptr;
    std::size_t size_ = 0;
};

/// Human-readable description of a validation failure: "LIB.silo: byte 1234: section checksum mismatch".
std::string describe(const silo_file_error& e, const std::string& file);
/// The same for a library check: "LIB.silo: byte 1234: NBRS neighbour index is past pose_count"
/// (no byte when the check has no single offending field).
std::string describe(const library_error& e, const std::string& file);

} // namespace silo::io
