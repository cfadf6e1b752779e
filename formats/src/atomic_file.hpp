// Internal: write a whole file atomically (a temporary file in the same folder,
// then rename), for the exporters of track_export.cpp and overlay.cpp.  A failed
// write leaves neither the target nor the temporary file behind.  Errors name
// the file and the reason (strerror).
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>

#include <unistd.h>

namespace silo::io::detail {

inline bool write_file_atomic(const std::string& path, std::string_view bytes, std::string& error) {
    namespace fs = std::filesystem;
    if (const fs::path parent = fs::path(path).parent_path(); !parent.empty() && !fs::is_directory(parent)) {
        error = "cannot write " + path + ": folder " + parent.string() + " does not exist";
        return false;
    }
    const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) {
        error = "cannot write " + path + ": " + std::strerror(errno);
        return false;
    }
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    const int saved = errno;
    const bool closed = std::fclose(f) == 0;
    if (!written || !closed) {
        error = "cannot write " + path + ": " + std::strerror(written ? errno : saved);
        std::remove(tmp.c_str());
        return false;
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        error = "cannot rename into " + path + ": " + std::strerror(errno);
        std::remove(tmp.c_str());
        return false;
    }
    return true;
}

} // namespace silo::io::detail
