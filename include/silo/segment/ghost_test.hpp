// silo/segment/ghost_test.hpp - is a foreground blob an object, or a hole in the background model?
//
// What: when the background model is wrong somewhere (it absorbed a person who
//   stood still, or was started while someone was in view), the place the
//   person has left shows up as a "ghost": the frame differs from the model
//   there, but the frame is the true background.  An object and a ghost are
//   told apart by where the edges are: around a real object the frame has an
//   edge along the blob's border and the model has none; around a ghost the
//   model has the edge (the absorbed person's outline) and the frame has none.
//   measure_boundary_contrast sums, for every component, the L1 YCbCr
//   difference across its border in the frame and in the model; is_ghost
//   compares the two.
// Input -> output: W x H component labels (0 = background), the frame and the
//   model -> one boundary_contrast per component.  Across each border pair
//   (p inside, q outside, 4-neighbours) the difference is taken between the
//   pixel one step further in (when it is inside too) and the pixel one step
//   further out (when it is outside too), so a border that is off by a pixel
//   still sees the edge.
// Complexity: O(W*H).  Memory: the caller's span; no allocation.
// Errors: none; components with labels above out.size() are skipped, and
//   mismatched sizes measure nothing.
#ifndef SILO_SEGMENT_GHOST_TEST_HPP_INCLUDED
#define SILO_SEGMENT_GHOST_TEST_HPP_INCLUDED

#include "silo/base/image_view.hpp"
#include "silo/segment/background_pixel.hpp"
#include "silo/segment/color.hpp"

#include <cmath>
#include <cstdint>
#include <span>

namespace silo {

struct boundary_contrast {
    float frame = 0;         ///< summed |frame(in) - frame(out)|_1 over the border pairs
    float model = 0;         ///< summed |model(in) - model(out)|_1 over the same pairs
    std::int32_t pairs = 0;  ///< border pairs measured
};

/// Ghost: the border is an edge of the model, much more than of the frame.
/// @param[in] ratio  model contrast must exceed ratio * frame contrast (1 = plain majority)
constexpr bool is_ghost(const boundary_contrast& c, float ratio) noexcept {
    return c.pairs > 0 && ratio > 0 && c.model > ratio * c.frame;
}

/// @param[in]  labels  W x H, 0 background, k > 0 component k
/// @param[in]  frame   W x H frame in YCbCr
/// @param[in]  model   W x H background model
/// @param[out] out     out[k - 1] for component k, zeroed first
inline void measure_boundary_contrast(index_view labels, ycc_view frame, background_view model,
                                      std::span<boundary_contrast> out) noexcept {
    for (auto& c : out) c = boundary_contrast{};
    const int w = labels.width, h = labels.height;
    if (frame.width != w || frame.height != h || model.width != w || model.height != h) return;
    const std::size_t cap = out.size();
    constexpr int dx[4] = {1, -1, 0, 0};
    constexpr int dy[4] = {0, 0, 1, -1};
    for (int y = 0; y < h; ++y) {
        const std::int32_t* lrow = labels.row(y);
        for (int x = 0; x < w; ++x) {
            const std::int32_t k = lrow[x];
            if (k <= 0 || static_cast<std::size_t>(k) > cap) continue;
            boundary_contrast& c = out[static_cast<std::size_t>(k - 1)];
            for (int d = 0; d < 4; ++d) {
                const int qx = x + dx[d], qy = y + dy[d];
                if (!labels.contains(qx, qy) || labels.at(qx, qy) == k) continue;
                int ix = x - dx[d], iy = y - dy[d];
                if (!labels.contains(ix, iy) || labels.at(ix, iy) != k) {
                    ix = x;
                    iy = y;
                }
                int ox = qx + dx[d], oy = qy + dy[d];
                if (!labels.contains(ox, oy) || labels.at(ox, oy) == k) {
                    ox = qx;
                    oy = qy;
                }
                const ycc8 fi = frame.at(ix, iy), fo = frame.at(ox, oy);
                const background_pixel& mi = model.at(ix, iy);
                const background_pixel& mo = model.at(ox, oy);
                c.frame += static_cast<float>(std::abs(fi.y - fo.y) + std::abs(fi.cb - fo.cb) + std::abs(fi.cr - fo.cr));
                c.model += std::fabs(mi.mean[0] - mo.mean[0]) + std::fabs(mi.mean[1] - mo.mean[1]) +
                           std::fabs(mi.mean[2] - mo.mean[2]);
                ++c.pairs;
            }
        }
    }
}

} // namespace silo

#endif // SILO_SEGMENT_GHOST_TEST_HPP_INCLUDED
