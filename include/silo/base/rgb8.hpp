// silo/base/rgb8.hpp - the 8-bit RGB pixel of decoded video frames.
//
// What: `rgb8` is three bytes, red, green, blue, in that order in memory, so a
//   tightly packed buffer of W * H * 3 bytes (what stb_image and ffmpeg's
//   rgb24 produce) holds W * H rgb8 values.  `rgb_view` / `mutable_rgb_view`
//   are image views over such pixels (stride in pixels, not bytes).
// Input -> output: a plain aggregate; no conversion happens here.
// Complexity: O(1).  Memory: 3 bytes, alignment 1, no allocation.
// Errors: none.
#ifndef SILO_BASE_RGB8_HPP_INCLUDED
#define SILO_BASE_RGB8_HPP_INCLUDED

#include "silo/base/image_view.hpp"

#include <cstdint>

namespace silo {

struct rgb8 {
    std::uint8_t r = 0;
    std::uint8_t g = 0;
    std::uint8_t b = 0;
    friend constexpr bool operator==(rgb8, rgb8) noexcept = default;
};
static_assert(sizeof(rgb8) == 3 && alignof(rgb8) == 1, "rgb8 must be three packed bytes");

using rgb_view = image_view<const rgb8>;
using mutable_rgb_view = image_view<rgb8>;

} // namespace silo

#endif // SILO_BASE_RGB8_HPP_INCLUDED
