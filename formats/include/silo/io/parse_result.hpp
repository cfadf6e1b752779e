// silo/io/parse_result.hpp - the one error type of every silo::io parser.
//
// A parser never asserts on its input and never throws: it returns a
// parse_result.  On failure the result says what went wrong (a status code
// for programs, a sentence for people) and where: 1-based line and column and
// the 0-based byte offset into the parsed span.  `description()` renders the
// conventional compiler-style form, e.g.
//     02_01.bvh:412:7: frame 37 has 95 values, expected 96
// so editors and CI logs can jump to the spot (after pugixml's
// xml_parse_result and toml++'s source_region).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace silo::io {

enum class parse_status {
    ok = 0,
    io_error,           ///< the file could not be opened or read
    unexpected_end,     ///< the input ended where more was required
    unexpected_token,   ///< a keyword or brace other than the expected one
    bad_number,         ///< a token that should be a number is not one (or is out of range)
    unknown_channel,    ///< BVH channel name or ASF dof name not recognised
    unknown_bone,       ///< AMC names a bone the ASF does not define
    count_mismatch,     ///< a frame or block has the wrong number of values
    limit_exceeded,     ///< a declared size is over the configured limit for untrusted input
    duplicate_name,     ///< two joints/bones with one name
    invalid_value,      ///< a value that parses but makes no sense (negative frame time, ...)
};

/// Short stable name of a status, e.g. "bad_number".
constexpr std::string_view to_string(parse_status s) noexcept {
    switch (s) {
    case parse_status::ok: return "ok";
    case parse_status::io_error: return "io_error";
    case parse_status::unexpected_end: return "unexpected_end";
    case parse_status::unexpected_token: return "unexpected_token";
    case parse_status::bad_number: return "bad_number";
    case parse_status::unknown_channel: return "unknown_channel";
    case parse_status::unknown_bone: return "unknown_bone";
    case parse_status::count_mismatch: return "count_mismatch";
    case parse_status::limit_exceeded: return "limit_exceeded";
    case parse_status::duplicate_name: return "duplicate_name";
    case parse_status::invalid_value: return "invalid_value";
    }
    return "unknown";
}

struct parse_result {
    parse_status status = parse_status::ok;
    std::size_t line = 0;        ///< 1-based; 0 when not tied to a position (e.g. io_error)
    std::size_t column = 0;      ///< 1-based, in bytes
    std::size_t byte_offset = 0; ///< 0-based offset into the parsed span
    std::string message;         ///< what was expected / found, without the position
    std::string source;          ///< file name (or "<memory>") for description()

    explicit operator bool() const noexcept { return status == parse_status::ok; }
    bool ok() const noexcept { return status == parse_status::ok; }

    /// "file:line:col: message" (or "file: message" without a position).
    std::string description() const {
        std::string out = source.empty() ? std::string("<memory>") : source;
        if (line > 0) {
            out += ':';
            out += std::to_string(line);
            out += ':';
            out += std::to_string(column);
        }
        out += ": ";
        out += message.empty() ? std::string(to_string(status)) : message;
        return out;
    }
};

} // namespace silo::io
