// silo/segment/background_pixel.hpp - the per-pixel background model shared by every estimator.
//
// What: a background model is a W x H image of `background_pixel`: for each of
//   Y, Cb, Cr a robust mean and the inverse of a robust spread (a standard
//   deviation, floored at the noise level).  The batch estimate
//   (background_model.hpp), the online model (online_background.hpp) and a
//   background plate all produce this one type, so foreground labelling
//   (foreground.hpp) does not know which of them it is reading.
//   `deviation_sq` is the squared distance of a pixel from its model in spread
//   units, with the chroma terms weighted.
// Input -> output: none here beyond the two small helpers.
// Complexity: O(1).  Memory: 24 bytes a pixel, owned by the caller.
// Errors: none.
#ifndef SILO_SEGMENT_BACKGROUND_PIXEL_HPP_INCLUDED
#define SILO_SEGMENT_BACKGROUND_PIXEL_HPP_INCLUDED

#include "silo/base/image_view.hpp"
#include "silo/segment/color.hpp"

namespace silo {

struct background_pixel {
    float mean[3] = {0, 128, 128};     ///< Y, Cb, Cr
    float inv_spread[3] = {1, 1, 1};   ///< 1 / spread of Y, Cb, Cr (spread in grey levels)
};

using background_view = image_view<const background_pixel>;
using mutable_background_view = image_view<background_pixel>;

/// The noise floor of the spread: no pixel is trusted to be steadier than this (grey levels).
/// JPEG / MPEG quantisation and sensor noise make single-level spreads meaningless.
struct spread_floor {
    float luma = 4.0f;
    float chroma = 2.0f;
};

/// Squared deviation of `x` from `m` in spread units: z_Y^2 + chroma_weight * (z_Cb^2 + z_Cr^2).
inline float deviation_sq(ycc8 x, const background_pixel& m, float chroma_weight) noexcept {
    const float zy = (static_cast<float>(x.y) - m.mean[0]) * m.inv_spread[0];
    const float zb = (static_cast<float>(x.cb) - m.mean[1]) * m.inv_spread[1];
    const float zr = (static_cast<float>(x.cr) - m.mean[2]) * m.inv_spread[2];
    return zy * zy + chroma_weight * (zb * zb + zr * zr);
}

/// Start a model from one frame: means = the frame, spreads = the floor.
inline void init_background(ycc_view frame, spread_floor floor, mutable_background_view out) noexcept {
    const int w = frame.width < out.width ? frame.width : out.width;
    const int h = frame.height < out.height ? frame.height : out.height;
    const float il = 1.0f / (floor.luma > 0 ? floor.luma : 1.0f);
    const float ic = 1.0f / (floor.chroma > 0 ? floor.chroma : 1.0f);
    for (int y = 0; y < h; ++y) {
        const ycc8* f = frame.row(y);
        background_pixel* o = out.row(y);
        for (int x = 0; x < w; ++x) {
            o[x].mean[0] = f[x].y;
            o[x].mean[1] = f[x].cb;
            o[x].mean[2] = f[x].cr;
            o[x].inv_spread[0] = il;
            o[x].inv_spread[1] = ic;
            o[x].inv_spread[2] = ic;
        }
    }
}

} // namespace silo

#endif // SILO_SEGMENT_BACKGROUND_PIXEL_HPP_INCLUDED
