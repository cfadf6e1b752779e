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
