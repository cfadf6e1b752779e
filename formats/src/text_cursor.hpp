// Internal: a whitespace-token cursor over a text span that knows its line and
// column, shared by the BVH and ASF/AMC readers.  Numbers are parsed with
// std::from_chars (locale-proof); '+' signs and a leading '.' are accepted.
#pragma once

#include "silo/io/parse_result.hpp"

#include <charconv>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <system_error>

namespace silo::io::detail {

inline bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

struct token {
    std::string_view text;
    std::size_t line = 0, column = 0, offset = 0;
    bool empty() const noexcept { return text.empty(); }
};

/// Parse a whole token as a finite double.
inline bool parse_double(std::string_view s, double& out) noexcept {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    if (s.empty()) return false;
    const char* first = s.data();
    const char* last = s.data() + s.size();
    auto [p, ec] = std::from_chars(first, last, out, std::chars_format::general);
    if (ec != std::errc() || p != last) return false;
    return std::isfinite(out);
}

/// Parse a whole token as a non-negative integer that fits in size_t.
inline bool parse_size(std::string_view s, std::size_t& out) noexcept {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    if (s.empty()) return false;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && p == s.data() + s.size();
}

class text_cursor {
public:
    text_cursor(std::span<const char> text, std::string_view source, std::size_t max_line_length)
        : text_(text.data(), text.size()), source_(source), max_line_(max_line_length) {}

    bool at_end() const noexcept { return pos_ >= text_.size(); }
    std::size_t line() const noexcept { return line_; }
    std::size_t column() const noexcept { return pos_ - line_start_ + 1; }
    std::size_t offset() const noexcept { return pos_; }
    std::size_t remaining() const noexcept { return pos_ < text_.size() ? text_.size() - pos_ : 0; }

    /// Skip spaces and newlines.  Fails (returns false, sets err) on an over-long line.
    bool skip_space(parse_result& err) {
        while (pos_ < text_.size()) {
            const char c = text_[pos_];
            if (c == '\n') {
                newline();
            } else if (is_space(c)) {
                ++pos_;
            } else {
                break;
            }
            if (!check_line(err)) return false;
        }
        return true;
    }

    /// Skip spaces but not newlines.
    void skip_inline_space() noexcept {
        while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
    }

    bool at_line_end() const noexcept { return pos_ >= text_.size() || text_[pos_] == '\n'; }

    /// Consume a newline if at one.
    void eat_newline() noexcept {
        if (pos_ < text_.size() && text_[pos_] == '\n') newline();
    }

    /// Next whitespace-delimited token (braces are tokens of their own).  Empty at end.
    bool next(token& t, parse_result& err) {
        if (!skip_space(err)) return false;
        t = here();
        return read_token_here(t, err);
    }

    /// Next token on the current line only (empty token at line end).
    bool next_inline(token& t, parse_result& err) {
        skip_inline_space();
        t = here();
        if (at_line_end()) return true;
        return read_token_here(t, err);
    }

    /// The rest of the current line, trimmed of surrounding space (for names that may hold spaces).
    token rest_of_line() {
        skip_inline_space();
        token t = here();
        std::size_t end = pos_;
        while (end < text_.size() && text_[end] != '\n') ++end;
        std::size_t trimmed = end;
        while (trimmed > pos_ && is_space(text_[trimmed - 1])) --trimmed;
        t.text = text_.substr(pos_, trimmed - pos_);
        pos_ = end;
        return t;
    }

    token here() const noexcept { return token{{}, line_, column(), pos_}; }

    parse_result error(parse_status s, const token& at, std::string message) const {
        parse_result r;
        r.status = s;
        r.line = at.line;
        r.column = at.column;
        r.byte_offset = at.offset;
        r.message = std::move(message);
        r.source = std::string(source_);
        return r;
    }
    parse_result error_here(parse_status s, std::string message) const { return error(s, here(), std::move(message)); }

private:
    bool read_token_here(token& t, parse_result& err) {
        if (pos_ >= text_.size()) return true;
        const std::size_t start = pos_;
        if (text_[pos_] == '{' || text_[pos_] == '}') {
            ++pos_;
        } else {
            while (pos_ < text_.size()) {
                const char c = text_[pos_];
                if (c == '\n' || is_space(c) || c == '{' || c == '}') break;
                ++pos_;
            }
        }
        t.text = text_.substr(start, pos_ - start);
        return check_line(err);
    }
    void newline() noexcept {
        ++pos_;
        ++line_;
        line_start_ = pos_;
    }
    bool check_line(parse_result& err) {
        if (pos_ - line_start_ > max_line_) {
            err = error_here(parse_status::limit_exceeded,
                             "line is longer than the limit of " + std::to_string(max_line_) + " bytes");
            return false;
        }
        return true;
    }

    std::string_view text_;
    std::string_view source_;
    std::size_t max_line_;
    std::size_t pos_ = 0;
    std::size_t line_ = 1;
    std::size_t line_start_ = 0;
};

inline bool iequals(std::string_view a, std::string_view b) noexcept {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        char x = a[i], y = b[i];
        if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
        if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
        if (x != y) return false;
    }
    return true;
}

/// Read a whole file into `out`.  Returns an io_error result naming the file on failure.
parse_result read_file(const std::string& path, std::string& out);

} // namespace silo::io::detail
