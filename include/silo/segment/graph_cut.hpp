// silo/segment/graph_cut.hpp - exact binary min-cut / max-flow on a 4-connected pixel grid.
//
// What: minimises, over labels L(p) in {foreground, background},
//     E(L) = sum_p [L(p) = bg] * max(t(p), 0) + [L(p) = fg] * max(-t(p), 0)
//          + sum over 4-neighbours p ~ q of [L(p) != L(q)] * w(p, q)
//   with a signed terminal term t (positive: the pixel prefers foreground, the
//   source side) and non-negative symmetric neighbour weights w, given as a
//   "right" image (w between (x, y) and (x + 1, y)) and a "down" image (w
//   between (x, y) and (x, y + 1)).  This is the graph-cut cleanup of Howe &
//   Deschamps 2004 (arXiv cs/0401017) with float capacities (their solver
//   truncated capacities to integers, which quantises the data term).
// Method: most pixels are decided before any flow is pushed.  A set S of
//   pixels with terminal terms of one sign can be fixed to that label when
//   every pixel p in S has |t(p)| >= the summed weights of p's edges leaving S
//   (flipping any part of S can then never lower E); the largest such sets are
//   found by peeling off, from every sign region, the pixels that break the
//   rule, which only ever looks at pixels near a sign change.  Fixed pixels are
//   folded into their free neighbours' terminal terms.  The remaining pixels, in
//   practice a band around the object borders, are cut exactly with the
//   Boykov-Kolmogorov augmenting-path algorithm (IEEE PAMI 26(9), 2004:
//   search trees grown from both terminals and reused between augmentations,
//   orphan adoption, and the time-stamp / distance heuristic of the paper).
// Input -> output: W x H terminal, right and down float images -> a W x H mask,
//   255 for foreground (the source side), 0 for background.  Ties between
//   equally good cuts go to background (the source side is the set of pixels
//   reachable from the source in the final residual graph).
// Complexity: O(W*H) set-up; the max-flow part is O(V^2 E |C|) in the worst
//   case but close to linear on image grids.
// Memory: a caller buffer of grid_cut_workspace::required_bytes(W, H) bytes
//   (about 46 bytes a pixel); no allocation.  A workspace carved for W x H
//   cuts any grid of at most W * H pixels (a sub-view of the frame, say).
// Errors: cut_status: bad_view, size_mismatch, workspace_too_small,
//   bad_weight (a negative or non-finite weight, or a non-finite terminal term).
#ifndef SILO_SEGMENT_GRAPH_CUT_HPP_INCLUDED
#define SILO_SEGMENT_GRAPH_CUT_HPP_INCLUDED

#include "silo/base/image_view.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>

namespace silo {

enum class cut_status : std::uint8_t {
    ok = 0,
    bad_view,            ///< an input or output view is not valid
    size_mismatch,       ///< the images differ in size, or W*H does not fit an int32
    workspace_too_small, ///< the workspace is smaller than required_bytes(W, H)
    bad_weight,          ///< a weight is negative or not finite, or a terminal term is not finite
};

constexpr const char* to_string(cut_status s) noexcept {
    switch (s) {
    case cut_status::ok: return "ok";
    case cut_status::bad_view: return "bad_view";
    case cut_status::size_mismatch: return "size_mismatch";
    case cut_status::workspace_too_small: return "workspace_too_small";
    case cut_status::bad_weight: return "bad_weight";
    }
    return "unknown";
}

struct cut_result {
    cut_status status = cut_status::ok;
    double flow = 0;        ///< max-flow through the free (not pre-fixed) pixels
    int free_pixels = 0;    ///< pixels left to the max-flow after the pre-fixing
    int augmentations = 0;  ///< augmenting paths found
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1; ///< bounding box of the foreground (x1 < x0: none)
    explicit operator bool() const noexcept { return status == cut_status::ok; }
};

/// Caller-owned memory of the grid max-flow, carved into per-pixel arrays.
/// Build it once per image size and reuse it for every frame; it never allocates.
class grid_cut_workspace {
public:
    /// Bytes needed for a W x H grid (with alignment slack); 0 for an empty or too large grid.
    static constexpr std::size_t required_bytes(int width, int height) noexcept {
        if (width <= 0 || height <= 0) return 0;
        const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
        if (n >= static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 4)) return 0;
        return 64 + n * bytes_per_pixel;
    }

    grid_cut_workspace() noexcept = default;

    /// @param[in] memory  at least required_bytes(width, height) bytes, alive while the workspace is used
    grid_cut_workspace(std::span<std::byte> memory, int width, int height) noexcept { reset(memory, width, height); }

    /// Re-carve over new memory / size; returns false (and becomes invalid) when the memory is too small.
    bool reset(std::span<std::byte> memory, int width, int height) noexcept {
        width_ = height_ = 0;
        const std::size_t need = required_bytes(width, height);
        if (need == 0 || memory.size() < need) return false;
        const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
        std::byte* p = memory.data();
        const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(p);
        p += (16u - a % 16u) % 16u;
        res_ = reinterpret_cast<float*>(p);
        p += 4 * n * sizeof(float);
        tr_ = reinterpret_cast<float*>(p);
        p += n * sizeof(float);
        ts_ = reinterpret_cast<std::int32_t*>(p);
        p += n * sizeof(std::int32_t);
        dist_ = reinterpret_cast<std::int32_t*>(p);
        p += n * sizeof(std::int32_t);
        active_ = reinterpret_cast<std::int32_t*>(p);
        p += n * sizeof(std::int32_t);
        orphans_ = reinterpret_cast<std::int32_t*>(p);
        p += n * sizeof(std::int32_t);
        tree_ = reinterpret_cast<std::uint8_t*>(p);
        p += n;
        parent_ = reinterpret_cast<std::uint8_t*>(p);
        p += n;
        alive_ = reinterpret_cast<std::uint8_t*>(p);
        p += n;
        queued_ = reinterpret_cast<std::uint8_t*>(p);
        p += n;
        mark_ = reinterpret_cast<std::uint8_t*>(p);
        p += n;
        touched_ = reinterpret_cast<std::int32_t*>(p);
        width_ = width;
        height_ = height;
        sparse_ready_ = false;
        return true;
    }

    bool valid() const noexcept { return width_ > 0 && height_ > 0; }
    int width() const noexcept { return width_; }
    int height() const noexcept { return height_; }
    /// Grids of up to this many pixels can be cut with this workspace (any shape, e.g. a sub-view).
    std::size_t pixels() const noexcept { return static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_); }

    /// Internal: the carved arrays, for the solver in silo::detail.
    struct arrays {
        float* res;
        float* tr;
        std::int32_t* ts;
        std::int32_t* dist;
        std::int32_t* active;
        std::int32_t* orphans;
        std::uint8_t* tree;
        std::uint8_t* parent;
        std::uint8_t* alive;
        std::uint8_t* queued;
        std::uint8_t* mark;
        std::int32_t* touched;
        bool* sparse_ready;
    };
    arrays detail_arrays() noexcept {
        return {res_, tr_, ts_, dist_, active_, orphans_, tree_, parent_, alive_, queued_, mark_, touched_, &sparse_ready_};
    }

private:
    static constexpr std::size_t bytes_per_pixel = 5 * sizeof(float) + 5 * sizeof(std::int32_t) + 5;

    int width_ = 0, height_ = 0;
    float* res_ = nullptr;          // residual capacity from a pixel to its neighbour, 4 per pixel
    float* tr_ = nullptr;           // residual terminal capacity: > 0 from the source, < 0 to the sink
    std::int32_t* ts_ = nullptr;    // time stamp of the last origin check
    std::int32_t* dist_ = nullptr;  // distance to the terminal at that time
    std::int32_t* active_ = nullptr; // FIFO of active pixels (circular)
    std::int32_t* orphans_ = nullptr; // FIFO of orphans (circular)
    std::uint8_t* tree_ = nullptr;  // free / source / sink / fixed
    std::uint8_t* parent_ = nullptr; // direction to the parent, or terminal / orphan
    std::uint8_t* alive_ = nullptr; // bit d: the edge in direction d exists
    std::uint8_t* queued_ = nullptr; // in the active FIFO
    std::uint8_t* mark_ = nullptr;   // sparse form: 1 candidate, 2 touched non-candidate
    std::int32_t* touched_ = nullptr; // sparse form: non-candidates the peeling freed
    bool sparse_ready_ = false;      // sparse form: tree is all fixed_bg, queued and mark all 0
};

namespace detail::gc {
// Directions: 0 = +x, 1 = -x, 2 = +y, 3 = -y; the opposite of d is d ^ 1.
inline constexpr std::uint8_t free_node = 0, source_tree = 1, sink_tree = 2, fixed_fg = 3, fixed_bg = 4;
inline constexpr std::uint8_t to_terminal = 4, orphan = 5, no_parent = 6;
inline constexpr std::int32_t infinite_dist = std::numeric_limits<std::int32_t>::max();

// The cut proper.  `weight(x, y, dir)` gives the (symmetric, >= 0) weight between (x, y) and its
// neighbour in direction dir.  It is asked only about edges at the border of the pre-fixed sets and
// inside the free band, which is what keeps a frame's cut cheap.
template <class Weight>
cut_result min_cut(float_view terminal, const Weight& weight, grid_cut_workspace& ws, mutable_mask_view out,
                   bool sparse = false, const std::int32_t* cand = nullptr, std::int32_t ncand = 0) noexcept {
    cut_result result;
    const grid_cut_workspace::arrays arr = ws.detail_arrays();
    float* const res = arr.res;
    float* const tr = arr.tr;
    std::int32_t* const ts = arr.ts;
    std::int32_t* const dist = arr.dist;
    std::int32_t* const active = arr.active;
    std::int32_t* const orphans = arr.orphans;
    std::uint8_t* const tree = arr.tree;
    std::uint8_t* const parent = arr.parent;
    std::uint8_t* const alive = arr.alive;
    std::uint8_t* const queued = arr.queued;
    std::uint8_t* const mark = arr.mark;
    std::int32_t* const touched = arr.touched;
    std::int32_t ntouched = 0;
    const int w = terminal.width, h = terminal.height;
    const std::int32_t n = w * h;
    const std::int32_t offset[4] = {1, -1, w, -w};
    auto alive_bits = [w, h](int x, int y) noexcept {
        return static_cast<std::uint8_t>((x + 1 < w ? 1 : 0) | (x > 0 ? 2 : 0) | (y + 1 < h ? 4 : 0) | (y > 0 ? 8 : 0));
    };
    bool bad = false;
    auto wt = [&](int x, int y, int dir) noexcept -> float {
        const float v = weight(x, y, dir);
        if (!(v >= 0.0f) || !std::isfinite(v)) {
            bad = true;
            return 0.0f;
        }
        return v;
    };

    // 1. Every pixel joins the set of its sign (fixed background for t < 0, foreground for t > 0);
    //    t == 0 is free.  Free pixels are listed in `orphans`.
    // 2. Peeling.  A set S of same-sign pixels can be fixed at once when every pixel p in S has
    //    |t(p)| >= the summed weights of its edges that leave S: flipping any part of S to the other
    //    label then never lowers E.  The largest such set is found by removing, until none is left,
    //    pixels that break the rule (their removal can only make their neighbours' edges leave S).
    //    Only pixels with a neighbour outside their set are ever examined; they are found while the
    //    sets are built (comparing with the left and upper neighbours) and kept in `active`.
    std::int32_t free_count = 0;
    std::int32_t stack = 0;
    auto push = [&](std::int32_t i) noexcept {
        if (queued[i] || tree[i] == free_node) return;
        queued[i] = 1;
        active[stack++] = i;
    };
    if (sparse) {
        // Unlisted pixels are fixed background between calls (the invariant of the sparse form);
        // only the candidates and the pixels the peeling frees are touched, and restored at the end.
        if (!*arr.sparse_ready) {
            const std::size_t cap = ws.pixels();
            std::memset(tree, fixed_bg, cap);
            std::memset(queued, 0, cap);
            std::memset(mark, 0, cap);
            *arr.sparse_ready = true;
        }
        *arr.sparse_ready = false; // until the end proves the invariant restored
        for (std::int32_t k = 0; k < ncand; ++k) {
            const std::int32_t i = cand[k];
            if (i < 0 || i >= n || mark[i]) continue; // out of range or listed twice
            const float t = terminal.at(i % w, i / w);
            if (!std::isfinite(t)) {
                result.status = cut_status::bad_weight;
                return result;
            }
            mark[i] = 1;
            const std::uint8_t ti = t < 0.0f ? fixed_bg : (t > 0.0f ? fixed_fg : free_node);
            tree[i] = ti;
            if (ti == free_node) orphans[free_count++] = i;
        }
        for (std::int32_t k = 0; k < ncand; ++k) {
            const std::int32_t i = cand[k];
            if (i < 0 || i >= n) continue;
            const int y = i / w, x = i - y * w;
            const std::uint8_t ti = tree[i];
            const std::uint8_t a = alive_bits(x, y);
            for (int dir = 0; dir < 4; ++dir)
                if ((a & (1u << dir)) && tree[i + offset[dir]] != ti) {
                    push(i);
                    push(i + offset[dir]);
                }
        }
    } else {
        *arr.sparse_ready = false; // the dense form writes every pixel's tree entry
        for (int y = 0; y < h; ++y) {
            const float* trow = terminal.row(y);
            const std::int32_t base = y * w;
            std::uint8_t* tr_row = tree + base;
            std::memset(queued + base, 0, static_cast<std::size_t>(w));
            // Three tight loops per row rather than one with everything in it: the branches below are
            // rarely taken (most pixels have a neighbour of their own sign), so they cost almost nothing.
            bool finite = true;
            for (int x = 0; x < w; ++x) {
                const float t = trow[x];
                finite = finite && std::isfinite(t);
                tr_row[x] = t < 0.0f ? fixed_bg : (t > 0.0f ? fixed_fg : free_node);
            }
            if (!finite) {
                result.status = cut_status::bad_weight;
                return result;
            }
            for (int x = 0; x < w; ++x)
                if (tr_row[x] == free_node) orphans[free_count++] = base + x;
            for (int x = 1; x < w; ++x)
                if (tr_row[x] != tr_row[x - 1]) {
                    push(base + x - 1);
                    push(base + x);
                }
            if (y > 0) {
                const std::uint8_t* up = tr_row - w;
                for (int x = 0; x < w; ++x)
                    if (tr_row[x] != up[x]) {
                        push(base + x - w);
                        push(base + x);
                    }
            }
        }
    }
    while (stack > 0) {
        const std::int32_t i = active[--stack];
        queued[i] = 0;
        const std::uint8_t ti = tree[i];
        if (ti == free_node) continue;
        const int y = i / w, x = i - y * w;
        const std::uint8_t a = alive_bits(x, y);
        float leaving = 0;
        for (int dir = 0; dir < 4; ++dir)
            if ((a & (1u << dir)) && tree[i + offset[dir]] != ti) leaving += wt(x, y, dir);
        if (std::fabs(terminal.at(x, y)) >= leaving) continue;
        tree[i] = free_node;
        orphans[free_count++] = i;
        if (sparse && mark[i] == 0) {
            mark[i] = 2;
            touched[ntouched++] = i;
        }
        for (int dir = 0; dir < 4; ++dir)
            if ((a & (1u << dir)) && tree[i + offset[dir]] == ti) push(i + offset[dir]);
    }
    // 3. The free pixels' capacities; fixed neighbours are folded into the terminal terms.
    for (std::int32_t k = 0; k < free_count; ++k) {
        const std::int32_t i = orphans[k];
        const int y = i / w, x = i - y * w;
        std::uint8_t a = alive_bits(x, y);
        float* c = res + 4 * i;
        float t = terminal.at(x, y);
        for (int dir = 0; dir < 4; ++dir) {
            c[dir] = 0.0f;
            if (!(a & (1u << dir))) continue;
            const float v = wt(x, y, dir);
            const std::uint8_t tj = tree[i + offset[dir]];
            if (tj == fixed_fg) {
                t += v; // labelling i background would pay this edge
            } else if (tj == fixed_bg) {
                t -= v;
            } else {
                c[dir] = v;
                continue;
            }
            a = static_cast<std::uint8_t>(a & ~(1u << dir));
        }
        alive[i] = a;
        tr[i] = t;
        queued[i] = 0;
    }
    if (bad) {
        result.status = cut_status::bad_weight;
        return result;
    }

    // 2. Boykov-Kolmogorov on the free pixels.
    std::int32_t a_head = 0, a_count = 0;
    std::int32_t o_head = 0, o_count = 0;
    auto set_active = [&](std::int32_t i) noexcept {
        if (queued[i]) return;
        queued[i] = 1;
        std::int32_t slot = a_head + a_count;
        if (slot >= n) slot -= n;
        active[slot] = i;
        ++a_count;
    };
    auto next_active = [&]() noexcept -> std::int32_t {
        while (a_count > 0) {
            const std::int32_t i = active[a_head];
            if (++a_head == n) a_head = 0;
            --a_count;
            queued[i] = 0;
            if (tree[i] == source_tree || tree[i] == sink_tree) return i;
        }
        return -1;
    };
    auto make_orphan = [&](std::int32_t i) noexcept {
        parent[i] = orphan;
        std::int32_t slot = o_head + o_count;
        if (slot >= n) slot -= n;
        orphans[slot] = i;
        ++o_count;
    };

    for (std::int32_t k = 0; k < free_count; ++k) {
        const std::int32_t i = orphans[k];
        ts[i] = 0;
        dist[i] = 1;
        if (tr[i] > 0.0f) {
            tree[i] = source_tree;
            parent[i] = to_terminal;
            set_active(i);
        } else if (tr[i] < 0.0f) {
            tree[i] = sink_tree;
            parent[i] = to_terminal;
            set_active(i);
        } else {
            parent[i] = no_parent;
        }
    }
    result.free_pixels = free_count;

    std::int32_t time = 0;
    std::int32_t current = -1;
    double flow = 0;
    for (;;) {
        std::int32_t i = current;
        if (i >= 0 && tree[i] != source_tree && tree[i] != sink_tree) i = -1;
        if (i < 0) {
            i = next_active();
            if (i < 0) break;
        }
        // Growth: look for an edge from the source tree to the sink tree.
        std::int32_t from = -1;
        int from_dir = 0;
        const std::uint8_t a = alive[i];
        if (tree[i] == source_tree) {
            for (int dir = 0; dir < 4; ++dir) {
                if (!(a & (1u << dir)) || !(res[4 * i + dir] > 0.0f)) continue;
                const std::int32_t j = i + offset[dir];
                if (tree[j] == free_node) {
                    tree[j] = source_tree;
                    parent[j] = static_cast<std::uint8_t>(dir ^ 1);
                    ts[j] = ts[i];
                    dist[j] = dist[i] + 1;
                    set_active(j);
                } else if (tree[j] == sink_tree) {
                    from = i;
                    from_dir = dir;
                    break;
                } else if (ts[j] <= ts[i] && dist[j] > dist[i]) {
                    parent[j] = static_cast<std::uint8_t>(dir ^ 1);
                    ts[j] = ts[i];
                    dist[j] = dist[i] + 1;
                }
            }
        } else {
            for (int dir = 0; dir < 4; ++dir) {
                if (!(a & (1u << dir))) continue;
                const std::int32_t j = i + offset[dir];
                if (!(res[4 * j + (dir ^ 1)] > 0.0f)) continue;
                if (tree[j] == free_node) {
                    tree[j] = sink_tree;
                    parent[j] = static_cast<std::uint8_t>(dir ^ 1);
                    ts[j] = ts[i];
                    dist[j] = dist[i] + 1;
                    set_active(j);
                } else if (tree[j] == source_tree) {
                    from = j;
                    from_dir = dir ^ 1;
                    break;
                } else if (ts[j] <= ts[i] && dist[j] > dist[i]) {
                    parent[j] = static_cast<std::uint8_t>(dir ^ 1);
                    ts[j] = ts[i];
                    dist[j] = dist[i] + 1;
                }
            }
        }
        ++time;
        if (from < 0) {
            current = -1;
            continue;
        }
        current = i;
        ++result.augmentations;

        // Augmentation along source root -> from -> to -> sink root.
        const std::int32_t to = from + offset[from_dir];
        float b = res[4 * from + from_dir];
        std::int32_t u = from;
        while (parent[u] != to_terminal) {
            const int pd = parent[u];
            const std::int32_t p = u + offset[pd];
            const float c = res[4 * p + (pd ^ 1)];
            if (c < b) b = c;
            u = p;
        }
        if (tr[u] < b) b = tr[u];
        u = to;
        while (parent[u] != to_terminal) {
            const int pd = parent[u];
            const float c = res[4 * u + pd];
            if (c < b) b = c;
            u += offset[pd];
        }
        if (-tr[u] < b) b = -tr[u];

        res[4 * from + from_dir] -= b;
        res[4 * to + (from_dir ^ 1)] += b;
        u = from;
        while (parent[u] != to_terminal) {
            const int pd = parent[u];
            const std::int32_t p = u + offset[pd];
            res[4 * u + pd] += b;
            float& c = res[4 * p + (pd ^ 1)];
            c -= b;
            if (!(c > 0.0f)) {
                c = 0.0f;
                make_orphan(u);
            }
            u = p;
        }
        tr[u] -= b;
        if (!(tr[u] > 0.0f)) {
            tr[u] = 0.0f;
            make_orphan(u);
        }
        u = to;
        while (parent[u] != to_terminal) {
            const int pd = parent[u];
            const std::int32_t p = u + offset[pd];
            res[4 * p + (pd ^ 1)] += b;
            float& c = res[4 * u + pd];
            c -= b;
            if (!(c > 0.0f)) {
                c = 0.0f;
                make_orphan(u);
            }
            u = p;
        }
        tr[u] += b;
        if (!(tr[u] < 0.0f)) {
            tr[u] = 0.0f;
            make_orphan(u);
        }
        flow += static_cast<double>(b);

        // Adoption.
        while (o_count > 0) {
            const std::int32_t o = orphans[o_head];
            if (++o_head == n) o_head = 0;
            --o_count;
            const std::uint8_t t_o = tree[o];
            const bool src = t_o == source_tree;
            const std::uint8_t ao = alive[o];
            int best = -1;
            std::int32_t best_d = infinite_dist;
            for (int dir = 0; dir < 4; ++dir) {
                if (!(ao & (1u << dir))) continue;
                const std::int32_t j0 = o + offset[dir];
                if (tree[j0] != t_o) continue;
                const float c = src ? res[4 * j0 + (dir ^ 1)] : res[4 * o + dir];
                if (!(c > 0.0f)) continue;
                // Does j0 still reach the terminal?
                std::int32_t j = j0, dd = 0;
                for (;;) {
                    if (ts[j] == time) {
                        dd += dist[j];
                        break;
                    }
                    const std::uint8_t pj = parent[j];
                    ++dd;
                    if (pj == to_terminal) {
                        ts[j] = time;
                        dist[j] = 1;
                        break;
                    }
                    if (pj == orphan || pj == no_parent) {
                        dd = infinite_dist;
                        break;
                    }
                    j += offset[pj];
                }
                if (dd == infinite_dist) continue;
                if (dd < best_d) {
                    best = dir;
                    best_d = dd;
                }
                std::int32_t k = dd;
                for (j = j0; ts[j] != time; j += offset[parent[j]]) {
                    ts[j] = time;
                    dist[j] = k--;
                }
            }
            if (best >= 0) {
                parent[o] = static_cast<std::uint8_t>(best);
                ts[o] = time;
                dist[o] = best_d + 1;
                continue;
            }
            // No parent: o leaves its tree; its neighbours may grow into it later.
            for (int dir = 0; dir < 4; ++dir) {
                if (!(ao & (1u << dir))) continue;
                const std::int32_t j = o + offset[dir];
                if (tree[j] != t_o) continue;
                const std::uint8_t pj = parent[j];
                if (pj == no_parent) continue;
                const float c = src ? res[4 * j + (dir ^ 1)] : res[4 * o + dir];
                if (c > 0.0f) set_active(j);
                if (pj != to_terminal && pj != orphan && j + offset[pj] == o) make_orphan(j);
            }
            tree[o] = free_node;
            parent[o] = no_parent;
        }
    }
    result.flow = flow;

    // 4. Labels: the source tree (what the source still reaches) is foreground.
    auto grow_box = [&](int x, int y) noexcept {
        if (result.x1 < result.x0) {
            result.x0 = result.x1 = x;
            result.y0 = result.y1 = y;
            return;
        }
        result.x0 = x < result.x0 ? x : result.x0;
        result.x1 = x > result.x1 ? x : result.x1;
        result.y0 = y < result.y0 ? y : result.y0;
        result.y1 = y > result.y1 ? y : result.y1;
    };
    if (!sparse) {
        for (int y = 0; y < h; ++y) {
            std::uint8_t* orow = out.row(y);
            const std::uint8_t* trow = tree + static_cast<std::ptrdiff_t>(y) * w;
            for (int x = 0; x < w; ++x) {
                const bool fg = trow[x] == source_tree || trow[x] == fixed_fg;
                orow[x] = fg ? std::uint8_t{255} : std::uint8_t{0};
                if (fg) grow_box(x, y);
            }
        }
        return result;
    }
    for (int y = 0; y < h; ++y) std::memset(out.row(y), 0, static_cast<std::size_t>(w));
    auto settle = [&](std::int32_t i) noexcept {
        const std::uint8_t t = tree[i];
        if (t == source_tree || t == fixed_fg) {
            const int y = i / w, x = i - y * w;
            out.at(x, y) = 255;
            grow_box(x, y);
        }
        tree[i] = fixed_bg; // restore the invariant
        mark[i] = 0;
    };
    for (std::int32_t k = 0; k < ncand; ++k)
        if (cand[k] >= 0 && cand[k] < n) settle(cand[k]);
    for (std::int32_t k = 0; k < ntouched; ++k) settle(touched[k]);
    *arr.sparse_ready = true;
    return result;
}

inline cut_status check_views(float_view terminal, mutable_mask_view out, const grid_cut_workspace& ws) noexcept {
    if (!terminal.is_valid() || !out.is_valid()) return cut_status::bad_view;
    const int w = terminal.width, h = terminal.height;
    if (out.width != w || out.height != h || grid_cut_workspace::required_bytes(w, h) == 0)
        return cut_status::size_mismatch;
    if (!ws.valid() || ws.pixels() < static_cast<std::size_t>(w) * static_cast<std::size_t>(h))
        return cut_status::workspace_too_small;
    return cut_status::ok;
}

} // namespace detail::gc

/// Minimum cut of the grid energy described at the top of this header, weights given as images.
/// @param[in]  terminal  W x H signed terminal terms t(p) (finite)
/// @param[in]  right     W x H weights to the right neighbour (>= 0; column W-1 is ignored)
/// @param[in]  down      W x H weights to the neighbour below (>= 0; row H-1 is ignored)
/// @param[in,out] ws     workspace carved for W x H
/// @param[out] out       W x H mask: 255 foreground (source side), 0 background
/// @return status (bad_view, size_mismatch, workspace_too_small, bad_weight), flow and counters
inline cut_result grid_min_cut(float_view terminal, float_view right, float_view down, grid_cut_workspace& ws,
                               mutable_mask_view out) noexcept {
    cut_result r;
    r.status = detail::gc::check_views(terminal, out, ws);
    if (r.status != cut_status::ok) return r;
    if (!right.is_valid() || !down.is_valid()) {
        r.status = cut_status::bad_view;
        return r;
    }
    if (right.width != terminal.width || right.height != terminal.height || down.width != terminal.width ||
        down.height != terminal.height) {
        r.status = cut_status::size_mismatch;
        return r;
    }
    auto weight = [&](int x, int y, int dir) noexcept -> float {
        switch (dir) {
        case 0: return right.at(x, y);
        case 1: return right.at(x - 1, y);
        case 2: return down.at(x, y);
        default: return down.at(x, y - 1);
        }
    };
    for (int y = 0; y < terminal.height; ++y)
        for (int x = 0; x < terminal.width; ++x) {
            const float rv = x + 1 < terminal.width ? right.at(x, y) : 0.0f;
            const float dv = y + 1 < terminal.height ? down.at(x, y) : 0.0f;
            if (!(rv >= 0.0f) || !(dv >= 0.0f) || !std::isfinite(rv) || !std::isfinite(dv)) {
                r.status = cut_status::bad_weight;
                return r;
            }
        }
    return detail::gc::min_cut(terminal, weight, ws, out);
}

/// The same cut with weights computed on demand: weight(x, y, dir) -> float for the neighbour of
/// (x, y) in direction dir (0 = +x, 1 = -x, 2 = +y, 3 = -y); it must be symmetric and >= 0.  Only
/// the edges near the undecided band are asked for, so a frame costs little more than a pass over t.
template <class Weight>
cut_result grid_min_cut(float_view terminal, const Weight& weight, grid_cut_workspace& ws,
                        mutable_mask_view out) noexcept {
    cut_result r;
    r.status = detail::gc::check_views(terminal, out, ws);
    if (r.status != cut_status::ok) return r;
    return detail::gc::min_cut(terminal, weight, ws, out);
}

/// The sparse form, for frames in which most pixels are surely background: `terminal` holds t for
/// every pixel, but only the pixels listed in `candidates` (raster indices y * W + x of the W x H
/// grid) may have t >= 0; every other pixel must have t < 0.  The cut then costs time in proportion
/// to the candidates and the band around them, not to the frame: unlisted pixels are kept as fixed
/// background inside the workspace between calls, and only what a call touches is restored.  The
/// result is the same as the dense form's when the precondition holds.  Indices out of range are
/// ignored; `out` is written everywhere.
template <class Weight>
cut_result grid_min_cut_sparse(float_view terminal, std::span<const std::int32_t> candidates, const Weight& weight,
                               grid_cut_workspace& ws, mutable_mask_view out) noexcept {
    cut_result r;
    r.status = detail::gc::check_views(terminal, out, ws);
    if (r.status != cut_status::ok) return r;
    if (candidates.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
        r.status = cut_status::size_mismatch;
        return r;
    }
    return detail::gc::min_cut(terminal, weight, ws, out, true, candidates.data(),
                               static_cast<std::int32_t>(candidates.size()));
}

} // namespace silo

#endif // SILO_SEGMENT_GRAPH_CUT_HPP_INCLUDED
