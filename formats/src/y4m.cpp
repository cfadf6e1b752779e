// YUV4MPEG2 reader: header parser over a span, frame reader over a stream.
#include "silo/io/y4m.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <system_error>

namespace silo::io {

namespace {

constexpr std::string_view magic = "YUV4MPEG2";
constexpr std::string_view frame_magic = "FRAME";

parse_result make_error(std::string_view source, parse_status s, std::size_t at, std::string what) {
    parse_result r;
    r.status = s;
    r.source = std::string(source);
    r.byte_offset = at;
    r.message = "y4m header at byte offset " + std::to_string(at) + ": " + what;
    return r;
}

bool parse_int(std::string_view s, long long& out) {
    if (s.empty()) return false;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && p == s.data() + s.size();
}

std::string quoted(std::string_view s) {
    std::string out = "'";
    for (char c : s.substr(0, 40)) out += (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) ? '?' : c;
    if (s.size() > 40) out += "...";
    out += "'";
    return out;
}

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    return out;
}

// "n:d" with n, d >= 0.
bool parse_ratio(std::string_view v, int& num, int& den) {
    const std::size_t colon = v.find(':');
    if (colon == std::string_view::npos) return false;
    long long n = 0, d = 0;
    if (!parse_int(v.substr(0, colon), n) || !parse_int(v.substr(colon + 1), d)) return false;
    if (n < 0 || d < 0 || n > 0x7fffffff || d > 0x7fffffff) return false;
    num = static_cast<int>(n);
    den = static_cast<int>(d);
    return true;
}

std::uint8_t clamp8(float v) {
    return static_cast<std::uint8_t>(v <= 0.0f ? 0.0f : (v >= 255.0f ? 255.0f : v + 0.5f));
}

} // namespace

std::size_t y4m_header::frame_bytes() const noexcept {
    const std::size_t w = static_cast<std::size_t>(width), h = static_cast<std::size_t>(height);
    switch (chroma) {
    case y4m_chroma::c420: return w * h + 2 * ((w + 1) / 2) * ((h + 1) / 2);
    case y4m_chroma::c422: return w * h + 2 * ((w + 1) / 2) * h;
    case y4m_chroma::c444: return 3 * w * h;
    case y4m_chroma::mono: return w * h;
    }
    return w * h;
}

parse_result parse_y4m_header(std::string_view data, y4m_header& out, std::string_view source,
                              const y4m_limits& limits) {
    out = y4m_header{};
    if (data.substr(0, magic.size()) != magic) {
        if (data.size() < magic.size() && magic.substr(0, data.size()) == data)
            return make_error(source, parse_status::unexpected_end, data.size(),
                              "the stream ends inside the 'YUV4MPEG2' signature");
        return make_error(source, parse_status::unexpected_token, 0,
                          "not a YUV4MPEG2 stream: expected 'YUV4MPEG2', found " + quoted(data.substr(0, 9)));
    }
    const std::size_t nl = data.find('\n');
    if (nl == std::string_view::npos || nl + 1 > limits.max_header_line) {
        if (data.size() >= limits.max_header_line || (nl != std::string_view::npos))
            return make_error(source, parse_status::limit_exceeded, limits.max_header_line,
                              "header line is longer than " + std::to_string(limits.max_header_line) + " bytes");
        return make_error(source, parse_status::unexpected_end, data.size(),
                          "the stream ends before the header line's newline");
    }
    bool have_w = false, have_h = false;
    std::size_t pos = magic.size();
    while (pos < nl) {
        if (data[pos] != ' ')
            return make_error(source, parse_status::unexpected_token, pos,
                              "expected a space before the next tag, found " + quoted(data.substr(pos, 1)));
        while (pos < nl && data[pos] == ' ') ++pos;
        if (pos >= nl) break;
        const std::size_t start = pos;
        std::size_t end = data.find(' ', pos);
        if (end == std::string_view::npos || end > nl) end = nl;
        const std::string_view tok = data.substr(start, end - start);
        const char tag = tok[0];
        const std::string_view v = tok.substr(1);
        pos = end;
        switch (tag) {
        case 'W':
        case 'H': {
            long long n = 0;
            const char* what = tag == 'W' ? "width" : "height";
            if (!parse_int(v, n))
                return make_error(source, parse_status::bad_number, start,
                                  std::string(what) + " " + quoted(tok) + " is not a whole number");
            if (n < 1)
                return make_error(source, parse_status::invalid_value, start,
                                  std::string(what) + " " + quoted(tok) + " must be at least 1");
            if (n > limits.max_dimension)
                return make_error(source, parse_status::limit_exceeded, start,
                                  std::string(what) + " " + quoted(tok) + " is over the limit of " +
                                      std::to_string(limits.max_dimension));
            (tag == 'W' ? out.width : out.height) = static_cast<int>(n);
            (tag == 'W' ? have_w : have_h) = true;
            break;
        }
        case 'F':
            if (!parse_ratio(v, out.fps_num, out.fps_den) || (out.fps_num > 0) != (out.fps_den > 0))
                return make_error(source, parse_status::bad_number, start,
                                  "frame rate " + quoted(tok) + " is not F<num>:<den>");
            break;
        case 'A':
            if (!parse_ratio(v, out.aspect_num, out.aspect_den))
                return make_error(source, parse_status::bad_number, start,
                                  "pixel aspect " + quoted(tok) + " is not A<num>:<den>");
            break;
        case 'I':
            if (v.size() != 1 || std::string_view("ptbm?").find(v[0]) == std::string_view::npos)
                return make_error(source, parse_status::unexpected_token, start,
                                  "interlacing " + quoted(tok) + " is not one of Ip It Ib Im I?");
            out.interlace = v[0];
            break;
        case 'C': {
            const std::string cs(v);
            if (cs == "420jpeg" || cs == "420paldv" || cs == "420mpeg2" || cs == "420")
                out.chroma = y4m_chroma::c420;
            else if (cs == "422")
                out.chroma = y4m_chroma::c422;
            else if (cs == "444")
                out.chroma = y4m_chroma::c444;
            else if (cs == "mono")
                out.chroma = y4m_chroma::mono;
            else
                return make_error(source, parse_status::invalid_value, start,
                                  "colour space " + quoted(tok) +
                                      " is not supported (8-bit C420jpeg, C420paldv, C420mpeg2, C420, C422, C444, Cmono)");
            out.colorspace = cs;
            break;
        }
        case 'X': {
            const std::string x = lower(v);
            if (x == "colorrange=full") out.full_range = true;
            if (x == "colorrange=limited") out.full_range = false;
            break;
        }
        default: break; // unknown tags are ignored, as the format asks
        }
    }
    if (!have_w || !have_h)
        return make_error(source, parse_status::invalid_value, nl,
                          std::string("the header has no ") + (!have_w ? "W (width)" : "H (height)") + " tag");
    if (static_cast<double>(out.width) * static_cast<double>(out.height) > static_cast<double>(1u << 28))
        return make_error(source, parse_status::limit_exceeded, 0, "frame size over 2^28 pixels");
    out.header_bytes = nl + 1;
    parse_result ok;
    ok.source = std::string(source);
    return ok;
}

void y4m_to_rgb(const y4m_header& h, const std::uint8_t* planes, std::uint8_t* rgb) {
    const int w = h.width, ht = h.height;
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(ht);
    const std::uint8_t* yp = planes;
    int cw = w, ch = ht, sx = 0, sy = 0;
    if (h.chroma == y4m_chroma::c420) {
        cw = (w + 1) / 2;
        ch = (ht + 1) / 2;
        sx = sy = 1;
    } else if (h.chroma == y4m_chroma::c422) {
        cw = (w + 1) / 2;
        sx = 1;
    }
    const std::uint8_t* up = planes + n;
    const std::uint8_t* vp = up + static_cast<std::size_t>(cw) * static_cast<std::size_t>(ch);
    const bool mono = h.chroma == y4m_chroma::mono;
    const float ys = h.full_range ? 1.0f : 255.0f / 219.0f;
    const float y0 = h.full_range ? 0.0f : 16.0f;
    const float cs = h.full_range ? 1.0f : 255.0f / 224.0f;
    for (int y = 0; y < ht; ++y) {
        const std::uint8_t* yr = yp + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
        const std::size_t crow = static_cast<std::size_t>(y >> sy) * static_cast<std::size_t>(cw);
        std::uint8_t* o = rgb + static_cast<std::size_t>(y) * static_cast<std::size_t>(w) * 3;
        for (int x = 0; x < w; ++x) {
            const float Y = (static_cast<float>(yr[x]) - y0) * ys;
            float r = Y, g = Y, b = Y;
            if (!mono) {
                const std::size_t ci = crow + static_cast<std::size_t>(x >> sx);
                const float U = (static_cast<float>(up[ci]) - 128.0f) * cs;
                const float V = (static_cast<float>(vp[ci]) - 128.0f) * cs;
                r = Y + 1.402f * V;
                g = Y - 0.344136f * U - 0.714136f * V;
                b = Y + 1.772f * U;
            }
            o[3 * x] = clamp8(r);
            o[3 * x + 1] = clamp8(g);
            o[3 * x + 2] = clamp8(b);
        }
    }
}

parse_result y4m_reader::error(parse_status s, std::size_t at, std::string message) const {
    parse_result r;
    r.status = s;
    r.source = source_;
    r.byte_offset = at;
    r.message = std::move(message);
    return r;
}

parse_result y4m_reader::open(std::FILE* f, std::string source, const y4m_limits& limits) {
    f_ = f;
    source_ = std::move(source);
    limits_ = limits;
    offset_ = 0;
    frames_ = 0;
    std::string line;
    for (;;) {
        const int c = std::fgetc(f_);
        if (c == EOF) break;
        line += static_cast<char>(c);
        if (c == '\n' || line.size() >= limits_.max_header_line) break;
    }
    if (line.empty() && std::ferror(f_)) return error(parse_status::io_error, 0, std::string("read error: ") + std::strerror(errno));
    if (line.empty()) return error(parse_status::unexpected_end, 0, "empty stream: no YUV4MPEG2 header");
    parse_result r = parse_y4m_header(line, header_, source_, limits_);
    if (!r) return r;
    offset_ = header_.header_bytes;
    planes_.clear(); // grown by read_frame as picture data arrives (see there)
    return r;
}

parse_result y4m_reader::read_frame(bool& got) {
    got = false;
    const std::size_t start = offset_;
    std::string line;
    for (;;) {
        const int c = std::fgetc(f_);
        if (c == EOF) break;
        line += static_cast<char>(c);
        if (c == '\n' || line.size() >= limits_.max_header_line) break;
    }
    if (line.empty()) {
        if (std::ferror(f_)) return error(parse_status::io_error, start, std::string("read error: ") + std::strerror(errno));
        parse_result ok;
        ok.source = source_;
        return ok; // clean end of stream
    }
    const std::string frame_no = std::to_string(frames_ + 1);
    if (line.back() != '\n' && line.size() < frame_magic.size() && frame_magic.substr(0, line.size()) == line)
        return error(parse_status::unexpected_end, start + line.size(),
                     "frame " + frame_no + " header at byte offset " + std::to_string(start) +
                         ": the stream ends inside its 'FRAME'");
    if (line.compare(0, frame_magic.size(), frame_magic) != 0 ||
        (line.size() > frame_magic.size() && line[frame_magic.size()] != ' ' && line[frame_magic.size()] != '\n')) {
        const std::string at = "frame " + frame_no + " header at byte offset " + std::to_string(start) + ": ";
        if (line.compare(0, magic.size(), magic) == 0) {
            // A second stream header where a frame should start: two streams glued together
            // (cat a.y4m b.y4m), or a producer that restarted, perhaps at another size.
            y4m_header next;
            const std::string was = std::to_string(header_.width) + "x" + std::to_string(header_.height);
            std::string what = at + "a new stream header " + quoted(line.substr(0, line.size() - (line.back() == '\n'))) +
                               " where a FRAME was expected";
            if (parse_y4m_header(line.back() == '\n' ? line : line + '\n', next, source_, limits_).ok() &&
                (next.width != header_.width || next.height != header_.height))
                what += ": the frame size changes from " + was + " to " + std::to_string(next.width) + "x" +
                        std::to_string(next.height) + " mid-stream, which one y4m stream cannot do";
            else
                what += " (concatenated streams?): one y4m stream has one header; this one's frames are " + was;
            return error(parse_status::unexpected_token, start, what);
        }
        std::string what = at + "expected 'FRAME', found " + quoted(line.substr(0, 16));
        if (frames_ > 0)
            what += " (after frame " + std::to_string(frames_) + "'s " + std::to_string(header_.frame_bytes()) +
                    " bytes of picture data: a frame of another size, or a corrupt stream)";
        return error(parse_status::unexpected_token, start, what);
    }
    if (line.back() != '\n') {
        if (line.size() >= limits_.max_header_line)
            return error(parse_status::limit_exceeded, start,
                         "frame " + frame_no + " header at byte offset " + std::to_string(start) + " is longer than " +
                             std::to_string(limits_.max_header_line) + " bytes");
        return error(parse_status::unexpected_end, start + line.size(),
                     "frame " + frame_no + " header at byte offset " + std::to_string(start) +
                         ": the stream ends before its newline");
    }
    offset_ += line.size();
    // The header's W and H are untrusted: grow the buffer (doubling, from 1 MB) only as the
    // bytes arrive, so a short stream that declares a huge frame never allocates its size.
    const std::size_t need = header_.frame_bytes();
    std::size_t n = 0;
    while (n < need) {
        const std::size_t chunk = std::min(need - n, std::max(n, std::size_t{1} << 20));
        if (planes_.size() < n + chunk) planes_.resize(n + chunk);
        const std::size_t got_now = std::fread(planes_.data() + n, 1, chunk, f_);
        n += got_now;
        if (got_now != chunk) break;
    }
    offset_ += n;
    if (n != need) {
        if (std::ferror(f_)) return error(parse_status::io_error, offset_, std::string("read error: ") + std::strerror(errno));
        return error(parse_status::unexpected_end, offset_,
                     "frame " + frame_no + " at byte offset " + std::to_string(start) + " is truncated: " +
                         std::to_string(n) + " of " + std::to_string(need) + " bytes of picture data");
    }
    ++frames_;
    got = true;
    parse_result ok;
    ok.source = source_;
    return ok;
}

parse_result y4m_reader::next(std::vector<std::uint8_t>& rgb, bool& got) {
    parse_result r = read_frame(got);
    if (!r || !got) return r;
    rgb.resize(static_cast<std::size_t>(header_.width) * static_cast<std::size_t>(header_.height) * 3);
    y4m_to_rgb(header_, planes_.data(), rgb.data());
    return r;
}

parse_result y4m_reader::skip(bool& got) { return read_frame(got); }

} // namespace silo::io
