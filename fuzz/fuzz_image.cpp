// fuzz_image - libFuzzer harness for image input (silo::io::decode_image, stb).
//
// What: the input is decoded from memory as the tools read frames and masks
//   (PNG, JPEG, BMP, PNM, TGA), with a 2^20-pixel limit so that no declared
//   size can make the harness allocate more than a few MB.  The first input
//   byte picks the channel count asked for (1, 3 or 4), so every conversion
//   path is reached.  A rejected input must name its source and say why.  A
//   decoded one must have the asked-for channels, positive sizes within the
//   limit and exactly width x height x channels bytes; it is then encoded with
//   encode_png, decoded again, and must give the same size and the same bytes
//   (PNG is lossless).
// Build: see fuzz_bvh.cpp.  Seeds: fuzz/corpus/image/ (README there).
#include "fuzz_common.hpp"

#include "silo/io/image_io.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using silo::fuzz::fail;
    silo::io::image_read_options o;
    o.max_pixels = std::size_t{1} << 20;
    o.channels = 3;
    if (size > 0) {
        // Only a byte that cannot start an image format selects the channels, so real files
        // (PNG 0x89, JPEG 0xFF, BMP 'B', PNM 'P', TGA ...) keep their first byte.
        const std::uint8_t c = data[0];
        if (c == 1 || c == 3 || c == 4) {
            o.channels = c;
            ++data;
            --size;
        }
    }
    silo::io::image8 img;
    const silo::io::parse_result r = silo::io::decode_image(std::span<const std::uint8_t>(data, size), "<fuzz>", img, o);
    if (!r) {
        if (r.source != "<fuzz>") fail("error does not name the source");
        if (r.message.empty()) fail("error without a message");
        return 0;
    }
    if (img.channels != o.channels) fail("channels", static_cast<std::size_t>(img.channels));
    if (img.width <= 0 || img.height <= 0) fail("size not positive");
    if (std::size_t(img.width) * std::size_t(img.height) > o.max_pixels) fail("decoded over the pixel limit");
    if (img.pixels.size() != std::size_t(img.width) * std::size_t(img.height) * std::size_t(img.channels))
        fail("pixel buffer size", img.pixels.size());

    std::string png;
    if (!silo::io::encode_png(img.pixels.data(), img.width, img.height, img.channels,
                              std::ptrdiff_t(img.width) * img.channels, png))
        fail("encode_png failed on a decoded image");
    silo::io::image8 back;
    const silo::io::parse_result r2 = silo::io::decode_image(
        std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(png.data()), png.size()), "<png>", back, o);
    if (!r2) {
        std::fprintf(stderr, "re-read of encode_png output failed: %s\n", r2.description().c_str());
        fail("encode_png output does not decode");
    }
    if (back.width != img.width || back.height != img.height || back.channels != img.channels)
        fail("PNG round trip: size or channels");
    if (back.pixels != img.pixels) fail("PNG round trip: pixels differ");
    return 0;
}
