// silo/io/text_output.hpp - what the writers of text outputs share: numbers and JSON strings
// appended to a buffer, and a file written atomically.
//
// WHY here: the tools, the batch pipeline (pipeline/) and the exporters all write poses.csv,
// points20.json and report.json style text; one definition keeps their digits the same.
// Files are written to "<name>.tmp-<pid>" and renamed into place, so a failed or interrupted
// run never leaves a half-written file behind.  Allocates (formats).
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>

#include <unistd.h>

namespace silo::io {

/// Write `data` to `path` atomically (temporary file in the same folder, then rename).
inline bool write_file_atomic(const std::string& path, std::string_view data, std::string& error) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    std::error_code ec;
    if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
    const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) {
        error = "cannot write " + path + ": " + std::strerror(errno);
        return false;
    }
    const bool ok_write = std::fwrite(data.data(), 1, data.size(), f) == data.size();
    const bool ok_close = std::fclose(f) == 0;
    if (!ok_write || !ok_close) {
        error = "cannot write " + path + ": " + std::strerror(errno);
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

/// Append a double in shortest round-trip-safe-enough form (%.*g).
inline void append_double(std::string& s, double v, int digits = 9) {
    char buf[64];
    if (v == 0) v = 0;
    const int n = std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    s.append(buf, n > 0 ? std::size_t(n) : 0);
}

/// JSON string literal.
inline void append_json_string(std::string& s, std::string_view v) {
    s += '"';
    for (char c : v) {
        switch (c) {
        case '"': s += "\\\""; break;
        case '\\': s += "\\\\"; break;
        case '\n': s += "\\n"; break;
        case '\r': s += "\\r"; break;
        case '\t': s += "\\t"; break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
                s += buf;
            } else {
                s += c;
            }
        }
    }
    s += '"';
}

} // namespace silo::io
