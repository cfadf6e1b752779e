// Image files through stb_image / stb_image_write (declarations only here;
// the implementation is compiled in third_party_impl.cpp).
#include "silo/io/image_io.hpp"

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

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
// file (at least the header), `total` its size.  Empty string when complete or not P5/P6.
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
    }
    ++pos; // the single whitespace byte before the samples
    const unsigned long long need = v[0] * v[1] * channels * (v[2] > 255 ? 2 : 1);
    const unsigned long long have = total > pos ? total - pos : 0;
    if (have >= need) return {};
    return "binary PNM is truncated: " + std::to_string(have) + " of " + std::to_string(need) + " bytes of pixel data";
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
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_file(f, &w, &h, &comp)) {
        std::fclose(f);
        const char* why = stbi_failure_reason();
        return fail(path, parse_status::invalid_value,
                    std::string("not a readable PNG/JPEG/BMP/PNM/TGA image: ") + (why ? why : "unknown format"));
    }
    if (static_cast<double>(w) * static_cast<double>(h) > static_cast<double>(options.max_pixels)) {
        std::fclose(f);
        return fail(path, parse_status::limit_exceeded, size_message(w, h, options.max_pixels));
    }
    {
        std::uint8_t head[1024];
        const std::size_t n = std::fread(head, 1, sizeof head, f);
        long total = -1;
        if (std::fseek(f, 0, SEEK_END) == 0) total = std::ftell(f);
        std::fseek(f, 0, SEEK_SET);
        const std::string cut = total < 0 ? std::string() : pnm_truncation({head, n}, static_cast<std::size_t>(total));
        if (!cut.empty()) {
            std::fclose(f);
            return fail(path, parse_status::unexpected_end, cut);
        }
    }
    stbi_uc* data = stbi_load_from_file(f, &w, &h, &comp, options.channels);
    std::fclose(f);
    return finish(path, data, w, h, options.channels, out);
}

parse_result decode_image(std::span<const std::uint8_t> bytes, std::string_view source, image8& out,
                          const image_read_options& options) {
    if (!channels_ok(options.channels))
        return fail(source, parse_status::invalid_value, "channels must be 1, 3 or 4");
    if (bytes.size() > static_cast<std::size_t>(0x7fffffff))
        return fail(source, parse_status::limit_exceeded, "image data over 2 GB");
    const int len = static_cast<int>(bytes.size());
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_memory(bytes.data(), len, &w, &h, &comp)) {
        const char* why = stbi_failure_reason();
        return fail(source, parse_status::invalid_value,
                    std::string("not a readable PNG/JPEG/BMP/PNM/TGA image: ") + (why ? why : "unknown format"));
    }
    if (static_cast<double>(w) * static_cast<double>(h) > static_cast<double>(options.max_pixels))
        return fail(source, parse_status::limit_exceeded, size_message(w, h, options.max_pixels));
    if (const std::string cut = pnm_truncation(bytes, bytes.size()); !cut.empty())
        return fail(source, parse_status::unexpected_end, cut);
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
