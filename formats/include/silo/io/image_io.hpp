// silo/io/image_io.hpp - reading PNG / JPEG / BMP / PNM images and writing PNG, through stb.
//
// Decoding and encoding go through stb_image / stb_image_write, whose
// implementation lives in exactly one translation unit
// (formats/src/third_party_impl.cpp); core headers never include stb.
// Images are 8-bit, interleaved, tightly packed.  Reading into an existing
// `image8` reuses its buffer, so a loop over same-sized frames allocates only
// once.  Untrusted sizes are capped (image_read_options::max_pixels) before
// anything is decoded.
#pragma once

#include "silo/io/parse_result.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace silo::io {

struct image8 {
    int width = 0;
    int height = 0;
    int channels = 0;                 ///< 1 grey, 3 RGB, 4 RGBA
    std::vector<std::uint8_t> pixels; ///< width * height * channels bytes, rows top to bottom
};

struct image_read_options {
    int channels = 3;                       ///< convert to this many channels (1, 3 or 4)
    std::size_t max_pixels = std::size_t{1} << 26; ///< refuse larger images (64 Mpixel) before decoding
};

/// Decode an image file (PNG, JPEG, BMP, PNM, TGA; palette PNGs expand through their palette).
parse_result read_image(const std::string& path, image8& out, const image_read_options& options = {});

/// Decode an image held in memory; `source` names it in errors.
parse_result decode_image(std::span<const std::uint8_t> bytes, std::string_view source, image8& out,
                          const image_read_options& options = {});

/// Encode 8-bit pixels as PNG into `out` (replacing its contents).
/// @param[in] stride_bytes  bytes between row starts (>= width * channels)
/// @return false when the sizes are invalid or the encoder failed
bool encode_png(const std::uint8_t* pixels, int width, int height, int channels, std::ptrdiff_t stride_bytes,
                std::string& out);

/// True for names whose extension read_image handles (.png .jpg .jpeg .bmp .pgm .ppm .pnm .tga, any case).
bool is_image_file_name(std::string_view path);

} // namespace silo::io
