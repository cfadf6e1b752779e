// Writing and mapping .silo containers (see silo/io/silo_file_writer.hpp).
#include "silo/io/silo_file_writer.hpp"

#include <cerrno>
#include <cstdio>
#include <filesystem>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace silo::io {
namespace {

namespace L = silo_file_layout;

void store_u16(unsigned char* p, std::uint16_t v) noexcept {
    p[0] = static_cast<unsigned char>(v);
    p[1] = static_cast<unsigned char>(v >> 8);
}
void store_u32(unsigned char* p, std::uint32_t v) noexcept {
    for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
void store_u64(unsigned char* p, std::uint64_t v) noexcept {
    for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
std::size_t align_up(std::size_t v, std::size_t a) noexcept { return (v + a - 1) / a * a; }

} // namespace

void silo_file_builder::add_section(std::uint32_t tag, std::span<const unsigned char> bytes, std::uint32_t count,
                                    std::uint32_t stride) {
    sections_.push_back({tag, count, stride, std::vector<unsigned char>(bytes.begin(), bytes.end())});
}

std::size_t silo_file_builder::required_bytes() const noexcept {
    std::size_t pos = L::header_bytes + sections_.size() * L::section_entry_bytes;
    for (const section& s : sections_) pos = align_up(pos, alignment_) + s.bytes.size();
    return pos;
}

std::size_t silo_file_builder::serialize_into(std::span<unsigned char> out) const noexcept {
    const std::size_t total = required_bytes();
    if (out.size() < total) return 0;
    unsigned char* p = out.data();
    std::memset(p, 0, total);
    std::memcpy(p + L::off_magic, L::magic, sizeof L::magic);
    store_u16(p + L::off_version_major, L::version_major);
    store_u16(p + L::off_version_minor, minor_);
    store_u32(p + L::off_header_bytes, L::header_bytes);
    store_u64(p + L::off_file_bytes, total);
    store_u64(p + L::off_table_offset, L::header_bytes);
    store_u32(p + L::off_section_count, static_cast<std::uint32_t>(sections_.size()));
    store_u32(p + L::off_flags, 0);
    store_u32(p + L::off_alignment, alignment_);
    std::size_t pos = L::header_bytes + sections_.size() * L::section_entry_bytes;
    for (std::size_t i = 0; i < sections_.size(); ++i) {
        const section& s = sections_[i];
        pos = align_up(pos, alignment_);
        if (!s.bytes.empty()) std::memcpy(p + pos, s.bytes.data(), s.bytes.size());
        unsigned char* e = p + L::header_bytes + i * L::section_entry_bytes;
        store_u32(e + L::entry_tag, s.tag);
        store_u32(e + L::entry_crc, crc32(s.bytes.data(), s.bytes.size()));
        store_u64(e + L::entry_offset, pos);
        store_u64(e + L::entry_size, s.bytes.size());
        store_u32(e + L::entry_count, s.count);
        store_u32(e + L::entry_stride, s.stride);
        pos += s.bytes.size();
    }
    store_u32(p + L::off_table_crc, crc32(p + L::header_bytes, sections_.size() * L::section_entry_bytes));
    store_u32(p + L::off_header_crc, crc32(p, L::off_header_crc));
    return total;
}

std::vector<unsigned char> silo_file_builder::serialize() const {
    std::vector<unsigned char> v(required_bytes());
    serialize_into(v);
    return v;
}

bool silo_file_builder::write_file(const std::string& path, std::string& error) const {
    const std::vector<unsigned char> bytes = serialize();
    const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) {
        error = "cannot write " + path + ": " + std::strerror(errno);
        return false;
    }
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed || std::rename(tmp.c_str(), path.c_str()) != 0) {
        error = "cannot write " + path + ": " + std::strerror(errno);
        std::remove(tmp.c_str());
        return false;
    }
    return true;
}

bool mapped_file::open(const std::string& path, std::string& error) {
    close();
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        error = path + ": cannot open: " + std::strerror(errno);
        return false;
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        error = path + ": not a regular file";
        ::close(fd);
        return false;
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
        void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
        if (m == MAP_FAILED) {
            error = path + ": cannot map: " + std::strerror(errno);
            ::close(fd);
            size_ = 0;
            return false;
        }
        data_ = static_cast<const unsigned char*>(m);
    }
    ::close(fd);
    return true;
}

void mapped_file::close() noexcept {
    if (data_) ::munmap(const_cast<unsigned char*>(data_), size_);
    data_ = nullptr;
    size_ = 0;
}

std::string describe(const silo_file_error& e, const std::string& file) {
    return file + ": byte " + std::to_string(e.offset) + ": " + e.message;
}

std::string describe(const library_error& e, const std::string& file) {
    if (e.offset == 0) return file + ": " + e.message;
    return file + ": byte " + std::to_string(e.offset) + ": " + e.message;
}

} // namespace silo::io
