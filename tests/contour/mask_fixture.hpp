// Test helpers for the silhouette stages: small owned masks, a seeded RNG,
// polygon rasterisation and brute-force references.  Tests may allocate; the
// code under test may not.
#pragma once

#include "silo/base/image_view.hpp"
#include "silo/base/point.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string_view>
#include <vector>

namespace silo::test {

/// An owned W x H mask with an optional row padding (stride = W + pad).
struct test_mask {
    int w = 0, h = 0, stride = 0;
    std::vector<std::uint8_t> px;

    test_mask() = default;
    test_mask(int width, int height, int pad = 0)
        : w(width), h(height), stride(width + pad),
          px(static_cast<std::size_t>(width + pad) * static_cast<std::size_t>(height > 0 ? height : 0), 0) {}

    /// Rows of text, '#' (or 'X', '1') = foreground, anything else background.
    static test_mask from_rows(std::initializer_list<std::string_view> rows) {
        int width = 0;
        for (auto r : rows) width = static_cast<int>(r.size()) > width ? static_cast<int>(r.size()) : width;
        test_mask m(width, static_cast<int>(rows.size()));
        int y = 0;
        for (auto r : rows) {
            for (int x = 0; x < static_cast<int>(r.size()); ++x) {
                const char c = r[static_cast<std::size_t>(x)];
                if (c == '#' || c == 'X' || c == '1') m.set(x, y);
            }
            ++y;
        }
        return m;
    }

    void set(int x, int y, std::uint8_t v = 1) {
        if (x >= 0 && y >= 0 && x < w && y < h) px[static_cast<std::size_t>(y) * static_cast<std::size_t>(stride) + static_cast<std::size_t>(x)] = v;
    }
    bool get(int x, int y) const {
        return x >= 0 && y >= 0 && x < w && y < h &&
               px[static_cast<std::size_t>(y) * static_cast<std::size_t>(stride) + static_cast<std::size_t>(x)] != 0;
    }
    void fill_rect(int x0, int y0, int x1, int y1) { // inclusive
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) set(x, y);
    }
    mask_view view() const { return mask_view(px.data(), w, h, stride); }
};

/// splitmix64: the same numbers on every platform and standard library.
struct rng {
    std::uint64_t s;
    explicit rng(std::uint64_t seed) : s(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
    double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
};

inline test_mask random_mask(rng& r, int w, int h, double density) {
    test_mask m(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (r.uniform() < density) m.set(x, y);
    return m;
}

/// Pixels whose centre lies inside the polygon (even-odd rule).
inline void fill_polygon(test_mask& m, const std::vector<point2f>& poly) {
    for (int y = 0; y < m.h; ++y)
        for (int x = 0; x < m.w; ++x) {
            bool in = false;
            const double px = x, py = y;
            for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
                const double xi = poly[i].x, yi = poly[i].y, xj = poly[j].x, yj = poly[j].y;
                if ((yi > py) != (yj > py) && px < (xj - xi) * (py - yi) / (yj - yi) + xi) in = !in;
            }
            if (in) m.set(x, y);
        }
}

inline void fill_disk(test_mask& m, double cx, double cy, double r) {
    for (int y = 0; y < m.h; ++y)
        for (int x = 0; x < m.w; ++x)
            if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) m.set(x, y);
}

/// Polygon rotated by `deg` degrees (clockwise on screen) about (cx, cy).
inline std::vector<point2f> rotated(const std::vector<point2f>& poly, double deg, double cx, double cy) {
    const double a = deg * 3.14159265358979323846 / 180.0, c = std::cos(a), s = std::sin(a);
    std::vector<point2f> out;
    for (const point2f p : poly) {
        const double dx = p.x - cx, dy = p.y - cy;
        out.push_back({static_cast<float>(cx + c * dx - s * dy), static_cast<float>(cy + s * dx + c * dy)});
    }
    return out;
}

} // namespace silo::test
