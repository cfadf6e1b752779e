// silo/io/text_output.hpp - what the writers of text outputs share: numbers and JSON strings
// appended to a buffer, and a file written atomically.
//
// WHY here: the tools, the batch pipeline (pipeline/) and the exporters all write poses.csv,
// points20.json and report.json style text; one definition keeps their digits the same.
// Files are written to "<name>.tmp-<pid>" and renamed into place (the exporters' own
// atomic_file.hpp), so a failed or interrupted run never leaves a half-written file behind.
// Allocates (formats).
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace silo::io {

/// Write `data` to `path` atomically (a temporary file in the same folder, then rename), creating
/// the folder if need be.  Errors name the file and the reason.
bool write_file_atomic(const std::string& path, std::string_view data, std::string& error);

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
