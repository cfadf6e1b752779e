// silo/track/silhouette_energy.hpp - zeta (Eq. 3) between a RENDERED pose and
// an observed mask, in pixels: the energy the refinement minimises (Eq. 6).
//
// What: the lookup's zeta compares the observation with a stored view; the
//   refinement needs it for poses no view holds, so it renders them.
//   observe_for_refinement() keeps, per frame, a region of interest (the
//   observed box grown by a margin), the distance transform of the observed
//   border inside it and the border's pixels.  Only the largest blob counts,
//   with its small holes filled: specks of segmentation noise and pin holes
//   are not border (with them, 2% of flipped pixels wrecked the refinement:
//   every speck pulled).  Larger holes (an arm against the hip) stay, as the
//   renderer makes them too.  silhouette_energy() renders a
//   pose into that region (body model ellipsoids, the library's renderer),
//   takes its border, and returns
//     mean over rendered border of d(observed border)
//   + mean over observed border of d(rendered border)
//   (both directions averaged, as the lookup's zeta).  Outside the region
//   the figure is clipped; a margin of a quarter of the figure's height keeps
//   that from mattering for poses near the observed one.
// Input -> output: mask -> refinement_observation; pose -> pixels.
// Memory: caller buffers (refinement_observation_bytes, silhouette_energy_workspace_bytes
//   for a region of at most `max_roi_pixels`); no allocation.
// Errors: observe_for_refinement returns false for an empty mask or small buffers.
#pragma once

#include "silo/base/image_view.hpp"
#include "silo/base/point.hpp"
#include "silo/body/body_dimensions.hpp"
#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/body/render_silhouette.hpp"
#include "silo/segment/connected_components.hpp"
#include "silo/features/distance_transform.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace silo {

/// One observed frame, as the refinement needs it.  Views into caller storage.
struct refinement_observation {
    int x0 = 0, y0 = 0, width = 0, height = 0; ///< region of interest in frame pixels
    const float* distance = nullptr;           ///< width x height: distance to the observed border
    const point2i* border = nullptr;           ///< observed border pixels, region coordinates
    std::size_t border_count = 0;
    const std::uint8_t* inside = nullptr;      ///< width x height: 1 where the (cleaned) silhouette is
    int frame_width = 0, frame_height = 0;     ///< the whole frame (its edges are not border)
    int box_x0 = 0, box_y0 = 0, box_x1 = 0, box_y1 = 0; ///< the silhouette's bounding box, frame pixels (x1, y1 exclusive)
};

namespace detail {
/// Border pixels of a mask: foreground with a 4-neighbour that is background or outside.
inline std::size_t mask_border(mask_view m, point2i* out, std::size_t cap) noexcept {
    std::size_t n = 0;
    for (int y = 0; y < m.height; ++y) {
        const std::uint8_t* r = m.row(y);
        for (int x = 0; x < m.width; ++x) {
            if (!r[x]) continue;
            const bool edge = x == 0 || y == 0 || x + 1 == m.width || y + 1 == m.height || !r[x - 1] || !r[x + 1] ||
                              !m.row(y - 1)[x] || !m.row(y + 1)[x];
            if (edge && n < cap) out[n++] = {x, y};
        }
    }
    return n;
}
inline std::byte* align64(std::byte* p) noexcept {
    const auto v = reinterpret_cast<std::uintptr_t>(p);
    return reinterpret_cast<std::byte*>((v + 63) & ~std::uintptr_t{63});
}
} // namespace detail

/// Bytes of storage for one observation whose region holds at most max_roi_pixels.
constexpr std::size_t refinement_observation_bytes(std::size_t max_roi_pixels) noexcept {
    return 4 * 64 + max_roi_pixels * (sizeof(float) + sizeof(point2i) + 1);
}

/// Bytes of scratch for silhouette_energy (and observe_for_refinement) for such regions and a frame
/// `frame_width` wide (the distance transform's row workspace).
constexpr std::size_t silhouette_energy_workspace_bytes(std::size_t max_roi_pixels, int frame_width) noexcept {
    return 4 * 64 + max_roi_pixels * (1 + sizeof(float) + sizeof(point2i)) +
           distance_transform_workspace_bytes(frame_width, 1);
}

/// Bytes of scratch for observe_for_refinement on a W x H mask.
constexpr std::size_t refinement_observe_workspace_bytes(int width, int height) noexcept {
    const std::size_t px = static_cast<std::size_t>(width > 0 ? width : 0) * static_cast<std::size_t>(height > 0 ? height : 0);
    return 5 * 64 + px * (sizeof(std::int32_t) + 1) + connected_components_workspace_bytes(width, height) +
           (max_components(width, height) + 2) * sizeof(std::int32_t) + distance_transform_workspace_bytes(width, 1);
}

/// Build the observation of one frame.
/// @param[in] mask     nonzero = person (the largest blob is taken, holes under hole_fraction of it filled)
/// @param[in] margin   region margin as a fraction of the observed box's height (default 1/4)
/// @param[in] storage  refinement_observation_bytes(max_roi_pixels); kept in use by `out`
/// @param[in] scratch  refinement_observe_workspace_bytes(W, H); clobbered
/// @return false when the mask is empty or the region exceeds max_roi_pixels
inline bool observe_for_refinement(mask_view mask, std::span<std::byte> storage, std::span<std::byte> scratch,
                                   std::size_t max_roi_pixels, refinement_observation& out, double margin = 0.25,
                                   double hole_fraction = 0.005) noexcept {
    if (!mask.is_valid() || mask.empty()) return false;
    if (storage.size() < refinement_observation_bytes(max_roi_pixels) ||
        scratch.size() < refinement_observe_workspace_bytes(mask.width, mask.height))
        return false;
    const int W = mask.width, H = mask.height;
    const std::size_t npx = mask.pixel_count();
    auto* labels = reinterpret_cast<std::int32_t*>(detail::align64(scratch.data()));
    auto* clean = reinterpret_cast<std::uint8_t*>(detail::align64(reinterpret_cast<std::byte*>(labels + npx)));
    std::byte* cc_ws = detail::align64(reinterpret_cast<std::byte*>(clean + npx));
    const std::size_t cc_bytes = connected_components_workspace_bytes(W, H);
    auto* area = reinterpret_cast<std::int32_t*>(detail::align64(cc_ws + cc_bytes));
    std::byte* dt_ws = detail::align64(reinterpret_cast<std::byte*>(area + max_components(W, H) + 2));
    // Steps 1 and 2 work on the mask's bounding box grown by one pixel (clipped to the frame), not
    // on the whole frame: every pixel outside the box is background joined to the frame's edge, and
    // inside the crop exactly the background components that reach the crop's edge are those, so
    // the blob, its filled holes and every label order are the same as on the whole frame.  WHY:
    // the person is a few percent of a frame, and the two labellings of the whole frame were most
    // of the cost of an observation (measured: BENCHMARKS.md, issue 18's speed).
    int bx0 = W, bx1 = -1, by0 = H, by1 = -1;
    for (int y = 0; y < H; ++y) {
        const std::uint8_t* r = mask.row(y);
        int x = 0;
        while (x < W && !r[x]) ++x;
        if (x == W) continue;
        int xr = W - 1;
        while (!r[xr]) --xr;
        bx0 = std::min(bx0, x);
        bx1 = std::max(bx1, xr);
        by0 = std::min(by0, y);
        by1 = y;
    }
    if (bx1 < 0) return false;
    const int cx0 = std::max(0, bx0 - 1), cy0 = std::max(0, by0 - 1);
    const int cw = std::min(W - 1, bx1 + 1) - cx0 + 1, ch = std::min(H - 1, by1 + 1) - cy0 + 1;
    const std::size_t cpx = static_cast<std::size_t>(cw) * static_cast<std::size_t>(ch);
    const mask_view crop(mask.row(cy0) + cx0, cw, ch, mask.stride);
    const mutable_index_view lab(labels, cw, ch);
    std::uint8_t* cclean = clean + (npx - cpx); // the crop's working copy, at the end of `clean`
    // 1. The largest 8-connected blob.
    cc_result cr = label_components(crop, lab, std::span<std::byte>(cc_ws, cc_bytes), connectivity::eight);
    if (cr.status != cc_status::ok || cr.count == 0) return false;
    std::fill(area, area + cr.count + 1, 0);
    for (std::size_t i = 0; i < cpx; ++i) ++area[labels[i]];
    std::int32_t best = 1;
    for (std::int32_t c = 2; c <= cr.count; ++c)
        if (area[c] > area[best]) best = c;
    const std::int32_t body_area = area[best];
    // 2. Fill its small holes: 4-connected background components off the frame's edge (the
    //    inverted blob: 255 where the person is not).
    for (std::size_t i = 0; i < cpx; ++i) cclean[i] = labels[i] == best ? 0 : 255;
    cr = label_components(mask_view(cclean, cw, ch), lab, std::span<std::byte>(cc_ws, cc_bytes), connectivity::four);
    if (cr.status != cc_status::ok) return false;
    std::fill(area, area + cr.count + 1, 0);
    for (std::size_t i = 0; i < cpx; ++i) ++area[labels[i]];
    for (int x = 0; x < cw; ++x) area[labels[x]] = area[labels[static_cast<std::size_t>(ch - 1) * cw + x]] = -1;
    for (int y = 0; y < ch; ++y) area[labels[static_cast<std::size_t>(y) * cw]] = area[labels[static_cast<std::size_t>(y) * cw + cw - 1]] = -1;
    const double hole_max = hole_fraction * body_area;
    for (std::size_t i = 0; i < cpx; ++i) {
        const std::int32_t l = labels[i];
        // foreground of the inverted image = background of the person
        cclean[i] = (l == 0 || (area[l] >= 0 && static_cast<double>(area[l]) <= hole_max)) ? 255 : 0;
    }
    // The cleaned mask in frame coordinates.  Rows are copied first to last: the crop sits at the
    // end of `clean`, so a copied row never lands on a crop row still to be read.
    int xmin = W, xmax = -1, ymin = H, ymax = -1;
    for (int y = 0; y < ch; ++y) {
        std::uint8_t* dst = clean + static_cast<std::size_t>(cy0 + y) * W + cx0;
        const std::uint8_t* src = cclean + static_cast<std::size_t>(y) * cw;
        // 3. Box (of the cleaned blob).
        for (int x = 0; x < cw; ++x)
            if (src[x]) {
                xmin = std::min(xmin, cx0 + x);
                xmax = std::max(xmax, cx0 + x);
                ymin = std::min(ymin, cy0 + y);
                ymax = std::max(ymax, cy0 + y);
            }
        std::memmove(dst, src, static_cast<std::size_t>(cw));
    }
    for (int y = 0; y < H; ++y) { // zero outside the crop's rectangle
        std::uint8_t* r = clean + static_cast<std::size_t>(y) * W;
        if (y < cy0 || y >= cy0 + ch) {
            std::fill(r, r + W, std::uint8_t{0});
        } else {
            std::fill(r, r + cx0, std::uint8_t{0});
            std::fill(r + cx0 + cw, r + W, std::uint8_t{0});
        }
    }
    if (xmax < 0) return false;
    const int m = std::max(4, static_cast<int>(std::lround(margin * (ymax - ymin + 1))));
    const int x0 = std::max(0, xmin - m), y0 = std::max(0, ymin - m);
    const int x1 = std::min(W - 1, xmax + m), y1 = std::min(H - 1, ymax + m);
    const int w = x1 - x0 + 1, h = y1 - y0 + 1;
    const std::size_t px = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    if (px > max_roi_pixels) return false;
    auto* dist = reinterpret_cast<float*>(detail::align64(storage.data()));
    auto* border = reinterpret_cast<point2i*>(detail::align64(reinterpret_cast<std::byte*>(dist + max_roi_pixels)));
    auto* inside = reinterpret_cast<std::uint8_t*>(detail::align64(reinterpret_cast<std::byte*>(border + max_roi_pixels)));
    const mask_view cm(clean, W, H);
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) inside[static_cast<std::size_t>(y - y0) * w + (x - x0)] = cm.at(x, y) ? 1 : 0;
    // The frame's own edges are not border (the person goes on beyond them): outside counts as person.
    std::size_t n = 0;
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            if (!cm.at(x, y)) continue;
            if (!cm.value_or(x - 1, y, 1) || !cm.value_or(x + 1, y, 1) || !cm.value_or(x, y - 1, 1) || !cm.value_or(x, y + 1, 1))
                border[n++] = {x - x0, y - y0};
        }
    if (n == 0) return false;
    if (distance_transform(std::span<const point2i>(border, n),
                           std::span<std::byte>(dt_ws, distance_transform_workspace_bytes(w, h)),
                           mutable_float_view(dist, w, h)) != dt_status::ok)
        return false;
    out = {x0, y0, w, h, dist, border, n, inside, W, H, xmin, ymin, xmax + 1, ymax + 1};
    return true;
}

/// Zeta (pixels) of pose q against one observation.
/// @param[in] scratch  silhouette_energy_workspace_bytes(max_roi_pixels, frame width) bytes; clobbered
inline float silhouette_energy(const body_dimensions& dims, const pose_vector& q, const refinement_observation& obs,
                               std::span<std::byte> scratch, body_shape shape = body_shape::normal) noexcept {
    const int w = obs.width, h = obs.height;
    const std::size_t px = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    const float worst = static_cast<float>(std::hypot(w, h));
    if (px == 0) return worst;
    std::byte* p = detail::align64(scratch.data());
    auto* dist = reinterpret_cast<float*>(p);
    auto* border = reinterpret_cast<point2i*>(detail::align64(reinterpret_cast<std::byte*>(dist + px)));
    auto* mask = reinterpret_cast<std::uint8_t*>(detail::align64(reinterpret_cast<std::byte*>(border + px)));
    std::byte* ws = detail::align64(reinterpret_cast<std::byte*>(mask + px));
    const std::size_t ws_bytes = distance_transform_workspace_bytes(w, h);
    if (ws + ws_bytes > scratch.data() + scratch.size()) return worst;

    body_pose_frames fk;
    forward_kinematics(dims, q, fk);
    std::array<part_shape, body_part_count> shapes;
    body_part_shapes(dims, fk, shapes, shape);
    ortho_camera cam;
    cam.scale = q[index(pose_parameter::image_scale)];
    cam.cx = q[index(pose_parameter::image_tx)] - obs.x0;
    cam.cy = q[index(pose_parameter::image_ty)] - obs.y0;
    std::fill(mask, mask + px, std::uint8_t{0});
    render_silhouette(shapes, cam, mutable_mask_view(mask, w, h));
    const std::size_t n = detail::mask_border(mask_view(mask, w, h), border, px);
    if (n == 0) return worst;
    double forward = 0;
    for (std::size_t i = 0; i < n; ++i) forward += obs.distance[static_cast<std::size_t>(border[i].y) * w + border[i].x];
    // Squared distances, rooted only where sampled: the square root of the whole region was a
    // quarter of the cost.
    if (distance_transform_sq(std::span<const point2i>(border, n), std::span<std::byte>(ws, ws_bytes),
                              mutable_float_view(dist, w, h)) != dt_status::ok)
        return worst;
    double reverse = 0;
    for (std::size_t i = 0; i < obs.border_count; ++i)
        reverse += std::sqrt(dist[static_cast<std::size_t>(obs.border[i].y) * w + obs.border[i].x]);
    return static_cast<float>(forward / static_cast<double>(n) +
                              reverse / static_cast<double>(std::max<std::size_t>(obs.border_count, 1)));
}

} // namespace silo
