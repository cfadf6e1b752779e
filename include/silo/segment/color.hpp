// silo/segment/color.hpp - the colour space of background subtraction: 8-bit YCbCr.
//
// What: `ycc8` holds luma Y and the two chroma differences Cb, Cr of a pixel,
//   full range (JPEG / BT.601: Y in 0..255, Cb and Cr centred on 128).  Luma
//   and chroma are kept apart because they are not equally reliable: JPEG and
//   MPEG frames carry block artefacts mostly in chroma, so the background
//   model floors and weighs the two separately.  `to_ycc` is exact integer
//   fixed-point (16 fractional bits), the same on every platform.
// Input -> output: rgb8 -> ycc8 per pixel; convert_to_ycc for a whole image.
// Complexity: O(1) per pixel.  Memory: none.  Errors: none (sizes are the
//   caller's precondition in convert_to_ycc; it converts the common area).
#ifndef SILO_SEGMENT_COLOR_HPP_INCLUDED
#define SILO_SEGMENT_COLOR_HPP_INCLUDED

#include "silo/base/image_view.hpp"
#include "silo/base/rgb8.hpp"

#include <cstdint>

namespace silo {

struct ycc8 {
    std::uint8_t y = 0;
    std::uint8_t cb = 128;
    std::uint8_t cr = 128;
    friend constexpr bool operator==(ycc8, ycc8) noexcept = default;
};
static_assert(sizeof(ycc8) == 3, "ycc8 must be three packed bytes");

using ycc_view = image_view<const ycc8>;
using mutable_ycc_view = image_view<ycc8>;

/// Full-range BT.601 RGB -> YCbCr, rounded to nearest.
constexpr ycc8 to_ycc(rgb8 p) noexcept {
    const std::int32_t r = p.r, g = p.g, b = p.b;
    const std::int32_t y = (19595 * r + 38470 * g + 7471 * b + 32768) >> 16;
    const std::int32_t cb = (-11059 * r - 21709 * g + 32768 * b + 8421376) >> 16;
    const std::int32_t cr = (32768 * r - 27439 * g - 5329 * b + 8421376) >> 16;
    return {static_cast<std::uint8_t>(y), static_cast<std::uint8_t>(cb > 255 ? 255 : cb),
            static_cast<std::uint8_t>(cr > 255 ? 255 : cr)};
}

/// Convert the common area of `in` and `out`.
inline void convert_to_ycc(rgb_view in, mutable_ycc_view out) noexcept {
    const int w = in.width < out.width ? in.width : out.width;
    const int h = in.height < out.height ? in.height : out.height;
    for (int y = 0; y < h; ++y) {
        const rgb8* s = in.row(y);
        ycc8* d = out.row(y);
        for (int x = 0; x < w; ++x) {
            const ycc8 c = to_ycc(s[x]);
            d[x].y = c.y; // field by field: a 3-byte struct copy stalls store forwarding
            d[x].cb = c.cb;
            d[x].cr = c.cr;
        }
    }
}

} // namespace silo

#endif // SILO_SEGMENT_COLOR_HPP_INCLUDED
