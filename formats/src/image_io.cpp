// Image files through stb_image / stb_image_write (declarations only here;
// the implementation is compiled in third_party_impl.cpp).
#include "silo/io/image_io.hpp"

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace silo::io {

namespace {

parse_result fail(std::string_view source, parse_status status, std::string message) {
    parse_result r;
    r.status = status;
    r.source = std::string(source);
    r.message = std::move(message);
    return r;
}

struct stbi_deleter {
    void operator()(stbi_uc* p) const noexcept { stbi_image_free(p); }
};

parse_result finish(std::string_view source, stbi_uc* data, int w, int h, int channels, image8& out) {
    std::unique_ptr<stbi_uc, stbi_deleter> owned(data);
    if (!data) {
        const char* why = stbi_failure_reason();
        return fail(source, parse_status::invalid_value,
                    std::string("cannot decode image: ") + (why ? why : "unknown error"));
    }
    // stb_image can return pixels for a header it read as 0 pixels wide or high (a PNM
    // whose magic is followed by garbage): not an image.
    if (w <= 0 || h <= 0)
        return fail(source, parse_status::invalid_value,
                    "cannot decode image: it is " + std::to_string(w) + " x " + std::to_string(h) + " pixels");
    const std::size_t bytes = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * static_cast<std::size_t>(channels);
    out.width = w;
    out.height = h;
    out.channels = channels;
    out.pixels.resize(bytes);
    std::memcpy(out.pixels.data(), data, bytes);
    parse_result r;
    r.source = std::string(source);
    return r;
}

bool channels_ok(int c) { return c == 1 || c == 3 || c == 4; }

// Binary PGM/PPM (P5/P6): stb_image 2.27 ignores a short read of the pixel data and
// returns the rest of its buffer uninitialised, so a cut file "decodes".  Check that the
// bytes after the header cover W x H x channels samples.  `head` is the start of the
// file (at least the header), `total` its size.  Empty string when complete or not P5/P6;
// also refuses header numbers that would overflow stb's int parsing.
std::string pnm_truncation(std::span<const std::uint8_t> head, std::size_t total) {
    if (head.size() < 2 || head[0] != 'P' || (head[1] != '5' && head[1] != '6')) return {};
    const std::size_t channels = head[1] == '5' ? 1 : 3;
    std::size_t pos = 2;
    unsigned long long v[3] = {0, 0, 0};
    for (unsigned long long& x : v) {
        for (;;) { // whitespace and '#' comments to the end of the line
            while (pos < head.size() && std::strchr(" \t\n\v\f\r", head[pos]) && head[pos]) ++pos;
            if (pos < head.size() && head[pos] == '#') {
                while (pos < head.size() && head[pos] != '\n' && head[pos] != '\r') ++pos;
                continue;
            }
            break;
        }
        if (pos >= head.size() || head[pos] < '0' || head[pos] > '9') return {}; // let stb report it
        while (pos < head.size() && head[pos] >= '0' && head[pos] <= '9' && x < (1ull << 40))
            x = x * 10 + (head[pos++] - '0');
        // stb_image 2.27 parses these into an int without an overflow check (UB past 2^31).
        if (x > 99'999'999) return "PNM header number " + std::to_string(x) + " is too large";
    }
    ++pos; // the single whitespace byte before the samples
    const unsigned long long need = v[0] * v[1] * channels * (v[2] > 255 ? 2 : 1);
    const unsigned long long have = total > pos ? total - pos : 0;
    if (have >= need) return {};
    return "binary PNM is truncated: " + std::to_string(have) + " of " + std::to_string(need) + " bytes of pixel data";
}

// JPEG: stb_image 2.27 builds a Huffman table from a DHT segment's 16 code counts without
// checking that they sum to at most 256, and then writes that many symbols into its
// 256-entry arrays (a heap overflow; upstream 2.28 checks).  Walk the marker segments as
// stb reads them (DHT tables while the segment length is positive) and refuse such a
// table first.  Empty string when fine or not a JPEG.
// stb_image 2.27 copies a zero-length IDAT chunk that comes before any data into its still null
// buffer (memcpy(NULL, p, 0): undefined behaviour, found by fuzz_image).  Such chunks carry nothing,
// so a PNG that has any is decoded from a copy without them (same pixels; each chunk has its own
// CRC).  Returns true and fills `out` only then.  stb copies the chunk's data as soon as it has
// read the 8-byte header, before its CRC, so an empty IDAT counts once its header is in the file
// even when the file ends inside its CRC (fuzz_image again: that one is dropped with the cut-off
// CRC; the file stays truncated and stb reports it).  Otherwise the walk stops at the first chunk
// that runs past the end, which stb reports as corrupt itself.
bool png_without_empty_idat(std::span<const std::uint8_t> b, std::vector<std::uint8_t>& out) {
    static constexpr std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
    if (b.size() < 8 || !std::equal(signature, signature + 8, b.begin())) return false;
    auto empty_idat = [&](std::size_t at) {
        return b[at] == 0 && b[at + 1] == 0 && b[at + 2] == 0 && b[at + 3] == 0 && b[at + 4] == 'I' && b[at + 5] == 'D' &&
               b[at + 6] == 'A' && b[at + 7] == 'T';
    };
    auto next = [&](std::size_t at) -> std::size_t { // offset after the chunk at `at`, or 0 if it runs past the end
        const std::uint64_t len = (std::uint64_t(b[at]) << 24) | (std::uint64_t(b[at + 1]) << 16) | (std::uint64_t(b[at + 2]) << 8) | b[at + 3];
        const std::uint64_t end = std::uint64_t(at) + 12 + len;
        return end <= b.size() ? std::size_t(end) : 0;
    };
    bool any = false;
    for (std::size_t at = 8; at + 8 <= b.size();) {
        if (empty_idat(at)) any = true;
        const std::size_t n = next(at);
        if (n == 0) break;
        at = n;
    }
    if (!any) return false;
    out.assign(b.begin(), b.begin() + 8);
    std::size_t at = 8;
    for (; at + 8 <= b.size();) {
        const std::size_t n = next(at);
        if (n == 0) {
            if (empty_idat(at)) at = b.size(); // an empty IDAT cut inside its CRC: dropped, the file stays cut
            break;
        }
        if (!empty_idat(at)) out.insert(out.end(), b.begin() + std::ptrdiff_t(at), b.begin() + std::ptrdiff_t(n));
        at = n;
    }
    out.insert(out.end(), b.begin() + std::ptrdiff_t(at), b.end()); // whatever is left, as it was
    return true;
}

std::string jpeg_defect(std::span<const std::uint8_t> b) {
    std::size_t p = 0; // stb takes any number of 0xFF fill bytes before each marker, SOI too
    while (p < b.size() && b[p] == 0xFF) ++p;
    if (p == 0 || p >= b.size() || b[p] != 0xD8) return {};
    ++p;
    while (p + 1 < b.size()) {
        if (b[p] != 0xFF || b[p + 1] == 0xFF) { // entropy-coded data, or a fill byte
            ++p;
            continue;
        }
        const std::uint8_t m = b[p + 1];
        if (m == 0x00 || m == 0x01 || m == 0xD8 || (m >= 0xD0 && m <= 0xD7)) { // stuffing, TEM, SOI, RSTn
            p += 2;
            continue;
        }
        if (m == 0xD9 || p + 4 > b.size()) return {}; // EOI, or cut: stb reports that
        const std::size_t len = (std::size_t(b[p + 2]) << 8) | b[p + 3];
        if (m == 0xC4) {
            long left = long(len) - 2;
            std::size_t q = p + 4;
            while (left > 0 && q < b.size()) {
                std::size_t n = 0; // stb reads 0 past the end of the data
                for (std::size_t i = 1; i <= 16; ++i) n += q + i < b.size() ? b[q + i] : 0;
                if (n > 256)
                    return "corrupt JPEG: the Huffman table at byte " + std::to_string(q) + " declares " +
                           std::to_string(n) + " codes (at most 256)";
                q += 17 + n;
                left -= long(17 + n);
            }
        }
        p += 2 + len;
    }
    return {};
}

// Grey/RGB to `to` channels, as stb_image converts (its luma weights 77, 150, 29).
void convert_channels(image8& img, int to) {
    const int from = img.channels;
    if (from == to) return;
    const std::size_t n = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
    std::vector<std::uint8_t> out(n * static_cast<std::size_t>(to));
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t* s = img.pixels.data() + i * static_cast<std::size_t>(from);
        std::uint8_t* d = out.data() + i * static_cast<std::size_t>(to);
        const std::uint8_t r = s[0], g = from >= 3 ? s[1] : s[0], b = from >= 3 ? s[2] : s[0];
        const std::uint8_t a = from == 4 ? s[3] : from == 2 ? s[1] : 255;
        if (to == 1) {
            d[0] = from >= 3 ? static_cast<std::uint8_t>((r * 77 + g * 150 + 29 * b) >> 8) : r;
        } else {
            d[0] = r;
            d[1] = g;
            d[2] = b;
            if (to == 4) d[3] = a;
        }
    }
    img.pixels = std::move(out);
    img.channels = to;
}

std::string size_message(int w, int h, std::size_t max_pixels) {
    return "image is " + std::to_string(w) + " x " + std::to_string(h) + " pixels, over the limit of " +
           std::to_string(max_pixels) + " pixels";
}

} // namespace

parse_result read_image(const std::string& path, image8& out, const image_read_options& options) {
    if (!channels_ok(options.channels))
        return fail(path, parse_status::invalid_value, "channels must be 1, 3 or 4");
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return fail(path, parse_status::io_error, std::string("cannot open file: ") + std::strerror(errno));
    // The whole file, so that decode_image's checks of the bytes (PNM length, JPEG tables)
    // apply to files too.
    std::vector<std::uint8_t> bytes;
    std::uint8_t buf[1 << 16];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
        bytes.insert(bytes.end(), buf, buf + n);
        if (bytes.size() > static_cast<std::size_t>(0x7fffffff)) {
            std::fclose(f);
            return fail(path, parse_status::limit_exceeded, "image file over 2 GB");
        }
    }
    const bool read_error = std::ferror(f) != 0;
    std::fclose(f);
    if (read_error) return fail(path, parse_status::io_error, std::string("read error: ") + std::strerror(errno));
    return decode_image(bytes, path, out, options);
}

parse_result decode_image(std::span<const std::uint8_t> bytes, std::string_view source, image8& out,
                          const image_read_options& options) {
    if (!channels_ok(options.channels))
        return fail(source, parse_status::invalid_value, "channels must be 1, 3 or 4");
    if (std::vector<std::uint8_t> cleaned; png_without_empty_idat(bytes, cleaned))
        return decode_image(cleaned, source, out, options); // has no empty IDAT now: no second round
    if (bytes.size() > static_cast<std::size_t>(0x7fffffff))
        return fail(source, parse_status::limit_exceeded, "image data over 2 GB");
    const int len = static_cast<int>(bytes.size());
    if (const std::string bad = jpeg_defect(bytes); !bad.empty()) return fail(source, parse_status::invalid_value, bad);
    if (const std::string bad = pnm_truncation(bytes, bytes.size()); !bad.empty()) // before stb parses it
        return fail(source, bad.find("truncated") != std::string::npos ? parse_status::unexpected_end : parse_status::limit_exceeded, bad);
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_memory(bytes.data(), len, &w, &h, &comp)) {
        const char* why = stbi_failure_reason();
        return fail(source, parse_status::invalid_value,
                    std::string("not a readable PNG/JPEG/BMP/PNM/TGA image: ") + (why ? why : "unknown format"));
    }
    if (static_cast<double>(w) * static_cast<double>(h) > static_cast<double>(options.max_pixels))
        return fail(source, parse_status::limit_exceeded, size_message(w, h, options.max_pixels));
    if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '6') && comp != options.channels &&
        stbi_is_16_bit_from_memory(bytes.data(), len)) {
        // stb_image 2.27 changes the channels of a 16-bit PNM with its 8-bit converter and
        // then reads past that buffer (found by fuzz_image): decode as stored, convert here.
        stbi_uc* stored = stbi_load_from_memory(bytes.data(), len, &w, &h, &comp, 0);
        parse_result r = finish(source, stored, w, h, comp, out);
        if (r) convert_channels(out, options.channels);
        return r;
    }
    stbi_uc* data = stbi_load_from_memory(bytes.data(), len, &w, &h, &comp, options.channels);
    return finish(source, data, w, h, options.channels, out);
}

bool encode_png(const std::uint8_t* pixels, int width, int height, int channels, std::ptrdiff_t stride_bytes,
                std::string& out) {
    out.clear();
    if (!pixels || width <= 0 || height <= 0 || !channels_ok(channels) ||
        stride_bytes < static_cast<std::ptrdiff_t>(width) * channels || stride_bytes > 0x7fffffff)
        return false;
    auto sink = [](void* ctx, void* data, int size) {
        static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
    };
    return stbi_write_png_to_func(sink, &out, width, height, channels, pixels, static_cast<int>(stride_bytes)) != 0;
}

bool is_image_file_name(std::string_view path) {
    const std::size_t dot = path.rfind('.');
    const std::size_t slash = path.find_last_of("/\\");
    if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return false;
    std::string ext(path.substr(dot + 1));
    for (char& c : ext) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    return ext == "png" || ext == "jpg" || ext == "jpeg" || ext == "bmp" || ext == "pgm" || ext == "ppm" ||
           ext == "pnm" || ext == "tga";
}

} // namespace silo::io
