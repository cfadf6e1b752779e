// tools/common/cli.hpp - what every silo command-line tool shares:
// argument scanning, messages, progress on a terminal, atomic output files.
//
// Outputs are written to "<name>.tmp-<pid>" and renamed into place, so a
// failed or interrupted run never leaves a half-written file behind.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

namespace silo::cli {

/// Print "tool: error: message" (and a hint line when given) to stderr; returns exit code 1.
inline int fail(std::string_view tool, std::string_view message, std::string_view hint = {}) {
    std::fprintf(stderr, "%.*s: error: %.*s\n", int(tool.size()), tool.data(), int(message.size()), message.data());
    if (!hint.empty()) std::fprintf(stderr, "%.*s: hint: %.*s\n", int(tool.size()), tool.data(), int(hint.size()), hint.data());
    return 1;
}

/// Usage errors exit with 2, like most Unix tools.
inline int usage_error(std::string_view tool, std::string_view message) {
    std::fprintf(stderr, "%.*s: %.*s\nTry '%.*s --help'.\n", int(tool.size()), tool.data(), int(message.size()),
                 message.data(), int(tool.size()), tool.data());
    return 2;
}

inline bool stderr_is_terminal() { return ::isatty(2) == 1; }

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

/// A one-line progress bar on stderr, shown only on a terminal and unless quiet.
class progress {
public:
    progress(std::string label, std::size_t total, bool quiet)
        : label_(std::move(label)), total_(total), enabled_(!quiet && stderr_is_terminal()) {}
    ~progress() { finish(); }
    void update(std::size_t done) {
        if (!enabled_ || total_ == 0) return;
        const int pct = int(100.0 * double(done) / double(total_));
        if (pct == last_) return;
        last_ = pct;
        const int width = 30, fill = pct * width / 100;
        std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", label_.c_str(), fill, "##############################",
                     width - fill, "", pct);
        std::fflush(stderr);
    }
    void finish() {
        if (enabled_ && last_ >= 0) std::fprintf(stderr, "\n");
        enabled_ = false;
    }

private:
    std::string label_;
    std::size_t total_;
    bool enabled_;
    int last_ = -1;
};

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

} // namespace silo::cli
