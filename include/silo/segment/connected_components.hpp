// silo/segment/connected_components.hpp - labelling of a binary mask's connected components.
//
// What: every nonzero pixel of a mask gets the label (1..count) of its 4- or
//   8-connected component, every zero pixel label 0; labels are numbered in
//   raster order of each component's first pixel.  Also per-component areas and
//   bounding boxes, and keep_largest_component (the paper's last cleanup step).
// Method: two raster passes with a union-find table over provisional labels
//   (path halving, union by smaller root), then one pass that writes the
//   final compact labels.
// Input -> output: W x H mask -> W x H int32 label image (any stride) and a
//   count; component_stats into a caller span.
// Complexity: O(W*H * alpha(W*H)).  Memory: a caller buffer of
//   connected_components_workspace_bytes(W, H) bytes (4 bytes per provisional
//   label, at most W*H/2 + 2 of them); no allocation.
// Errors: cc_status: bad_view, size_mismatch, workspace_too_small,
//   too_many_components (the stats span is shorter than the component count;
//   the label image is still complete).
#ifndef SILO_SEGMENT_CONNECTED_COMPONENTS_HPP_INCLUDED
#define SILO_SEGMENT_CONNECTED_COMPONENTS_HPP_INCLUDED

#include "silo/base/image_view.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace silo {

enum class cc_status : std::uint8_t {
    ok = 0,
    bad_view,            ///< an input or output view is not valid
    size_mismatch,       ///< the label image is not W x H, or W*H does not fit an int32
    workspace_too_small, ///< workspace < connected_components_workspace_bytes(W, H)
    too_many_components, ///< the stats span holds fewer entries than there are components
};

constexpr const char* to_string(cc_status s) noexcept {
    switch (s) {
    case cc_status::ok: return "ok";
    case cc_status::bad_view: return "bad_view";
    case cc_status::size_mismatch: return "size_mismatch";
    case cc_status::workspace_too_small: return "workspace_too_small";
    case cc_status::too_many_components: return "too_many_components";
    }
    return "unknown";
}

enum class connectivity : std::uint8_t { four = 4, eight = 8 };

struct cc_result {
    cc_status status = cc_status::ok;
    int count = 0; ///< number of components (labels 1..count)
    explicit operator bool() const noexcept { return status == cc_status::ok; }
};

struct component_stats {
    std::int32_t area = 0;
    std::int32_t x0 = 0, y0 = 0, x1 = -1, y1 = -1; ///< inclusive bounding box
};

/// Upper bound on the number of components of a W x H mask (a checkerboard under 4-connectivity).
constexpr std::size_t max_components(int width, int height) noexcept {
    if (width <= 0 || height <= 0) return 0;
    return (static_cast<std::size_t>(width) * static_cast<std::size_t>(height) + 1u) / 2u;
}

/// Bytes of workspace label_components needs for a W x H mask (with alignment slack).
constexpr std::size_t connected_components_workspace_bytes(int width, int height) noexcept {
    if (width <= 0 || height <= 0) return 0;
    return alignof(std::int32_t) + sizeof(std::int32_t) * (max_components(width, height) + 2u);
}

namespace detail::cc {
inline std::int32_t find(std::int32_t* parent, std::int32_t x) noexcept {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}
inline void unite(std::int32_t* parent, std::int32_t a, std::int32_t b) noexcept {
    a = find(parent, a);
    b = find(parent, b);
    if (a == b) return;
    if (a < b)
        parent[b] = a;
    else
        parent[a] = b;
}
} // namespace detail::cc

/// Label the connected components of the nonzero pixels of `mask`.
/// @param[in]  mask       W x H, nonzero = foreground
/// @param[out] labels     W x H int32, 0 background, 1..count components
/// @param[in]  workspace  >= connected_components_workspace_bytes(W, H) bytes
/// @param[in]  conn       4- or 8-connectivity
/// @param[out] stats      optional: stats[k - 1] for label k (area and bounding box); may be shorter
///                        (then too_many_components, with the first stats.size() filled)
inline cc_result label_components(mask_view mask, mutable_index_view labels, std::span<std::byte> workspace,
                                  connectivity conn = connectivity::eight,
                                  std::span<component_stats> stats = {}) noexcept {
    cc_result r;
    if (!mask.is_valid() || !labels.is_valid()) {
        r.status = cc_status::bad_view;
        return r;
    }
    const int w = mask.width, h = mask.height;
    if (labels.width != w || labels.height != h ||
        static_cast<double>(w) * static_cast<double>(h) > static_cast<double>(std::numeric_limits<std::int32_t>::max() / 2)) {
        r.status = cc_status::size_mismatch;
        return r;
    }
    if (w == 0 || h == 0) return r;
    if (workspace.size() < connected_components_workspace_bytes(w, h)) {
        r.status = cc_status::workspace_too_small;
        return r;
    }
    std::byte* base = workspace.data();
    base += (alignof(std::int32_t) - reinterpret_cast<std::uintptr_t>(base) % alignof(std::int32_t)) % alignof(std::int32_t);
    std::int32_t* parent = reinterpret_cast<std::int32_t*>(base);
    const bool eight = conn == connectivity::eight;

    // Pass 1: provisional labels and their equivalences.
    std::int32_t next = 1;
    parent[0] = 0;
    for (int y = 0; y < h; ++y) {
        const std::uint8_t* m = mask.row(y);
        std::int32_t* l = labels.row(y);
        const std::int32_t* up = y > 0 ? labels.row(y - 1) : nullptr;
        for (int x = 0; x < w; ++x) {
            if (!m[x]) {
                l[x] = 0;
                continue;
            }
            std::int32_t lab = 0;
            auto take = [&](std::int32_t v) noexcept {
                if (v == 0) return;
                if (lab == 0)
                    lab = v;
                else if (v != lab)
                    detail::cc::unite(parent, lab, v);
            };
            if (x > 0) take(l[x - 1]);
            if (up) {
                take(up[x]);
                if (eight) {
                    if (x > 0) take(up[x - 1]);
                    if (x + 1 < w) take(up[x + 1]);
                }
            }
            if (lab == 0) {
                lab = next;
                parent[next] = next;
                ++next;
            }
            l[x] = lab;
        }
    }
    // Compact the roots to 1..count in order of first appearance.  parent[k] <= k always (a root is
    // the smallest label of its set, and halving only moves to ancestors), so by the time k is
    // reached, parent[k] already holds its final label, negated.
    std::int32_t count = 0;
    for (std::int32_t k = 1; k < next; ++k) {
        if (parent[k] == k)
            parent[k] = -(++count);
        else
            parent[k] = parent[parent[k]];
    }
    r.count = count;
    const std::size_t nstats = stats.size();
    for (std::size_t k = 0; k < nstats && k < static_cast<std::size_t>(count); ++k) stats[k] = component_stats{};
    // Pass 2: final labels and stats.
    for (int y = 0; y < h; ++y) {
        std::int32_t* l = labels.row(y);
        for (int x = 0; x < w; ++x) {
            if (!l[x]) continue;
            const std::int32_t f = -parent[l[x]];
            l[x] = f;
            if (static_cast<std::size_t>(f) <= nstats) {
                component_stats& s = stats[static_cast<std::size_t>(f - 1)];
                if (s.area == 0) {
                    s.x0 = s.x1 = x;
                    s.y0 = s.y1 = y;
                } else {
                    if (x < s.x0) s.x0 = x;
                    if (x > s.x1) s.x1 = x;
                    s.y1 = y;
                }
                ++s.area;
            }
        }
    }
    if (nstats < static_cast<std::size_t>(count) && nstats > 0) r.status = cc_status::too_many_components;
    return r;
}

} // namespace silo

#endif // SILO_SEGMENT_CONNECTED_COMPONENTS_HPP_INCLUDED
