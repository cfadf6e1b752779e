// Reading whole files for the span-based parsers: the only place in silo::io
// that touches FILE*.
#include "text_cursor.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace silo::io::detail {

parse_result read_file(const std::string& path, std::string& out) {
    parse_result r;
    r.source = path;
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) {
        r.status = parse_status::io_error;
        r.message = std::string("cannot open file: ") + std::strerror(errno);
        return r;
    }
    out.clear();
    char buf[1 << 16];
    for (;;) {
        const std::size_t n = std::fread(buf, 1, sizeof buf, f);
        out.append(buf, n);
        if (n < sizeof buf) break;
    }
    const bool failed = std::ferror(f) != 0;
    std::fclose(f);
    if (failed) {
        r.status = parse_status::io_error;
        r.message = "read error";
        out.clear();
    }
    return r;
}

} // namespace silo::io::detail
