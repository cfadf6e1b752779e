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

#include "silo/io/text_output.hpp"

#include <unistd.h>

namespace silo::cli {

using silo::io::append_double;      // (silo/io/text_output.hpp)
using silo::io::append_json_string;
using silo::io::write_file_atomic;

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

} // namespace silo::cli
