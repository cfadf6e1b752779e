// Synthetic clips for the segmentation tests: a textured, noisy background
// and rectangular "people" of a distinct colour, with fixed seeds.
#pragma once

#include "silo/base/rgb8.hpp"
#include "silo/segment/background_model.hpp"
#include "silo/segment/foreground.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace silo::test {

struct rect {
    int x0, y0, x1, y1; // inclusive
    bool contains(int x, int y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};

/// Full-range C444 y4m of w x h RGB frames (the converse of the reader's conversion).
inline std::string y4m_c444(int w, int h, const std::vector<std::vector<rgb8>>& frames) {
    std::string s = "YUV4MPEG2 W" + std::to_string(w) + " H" + std::to_string(h) + " F25:1 C444 XCOLORRANGE=FULL\n";
    for (const auto& f : frames) {
        s += "FRAME\n";
        std::string y, u, v;
        for (const rgb8& p : f) {
            const ycc8 c = to_ycc(p);
            y += static_cast<char>(c.y);
            u += static_cast<char>(c.cb);
            v += static_cast<char>(c.cr);
        }
        s += y + u + v;
    }
    return s;
}

class synthetic_scene {
public:
    synthetic_scene(int w, int h, std::uint32_t seed) : w_(w), h_(h), rng_(seed), bg_(static_cast<std::size_t>(w * h)) {
        std::uniform_int_distribution<int> tex(-10, 10);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const int base = 60 + 120 * x / std::max(1, w - 1);
                const int t = tex(rng_);
                bg_[static_cast<std::size_t>(y * w + x)] =
                    rgb8{clamp(base + t), clamp(base + 10 + t), clamp(base - 20 + y + t)};
            }
    }

    int width() const { return w_; }
    int height() const { return h_; }

    /// One frame: background + per-frame noise (sigma about `noise`), people drawn on top.
    std::vector<rgb8> frame(const std::vector<rect>& people, double noise = 2.0, rgb8 colour = {200, 40, 40}) {
        std::normal_distribution<double> nd(0.0, noise);
        std::vector<rgb8> f(bg_);
        for (int y = 0; y < h_; ++y)
            for (int x = 0; x < w_; ++x) {
                rgb8& p = f[static_cast<std::size_t>(y * w_ + x)];
                for (const rect& r : people)
                    if (r.contains(x, y)) p = rgb8{colour.r, static_cast<std::uint8_t>(colour.g + (x + y) % 7), colour.b};
                p = rgb8{clamp(p.r + static_cast<int>(nd(rng_))), clamp(p.g + static_cast<int>(nd(rng_))),
                         clamp(p.b + static_cast<int>(nd(rng_)))};
            }
        return f;
    }

    /// One frame with a person wherever `mask` (w x h, nonzero = person) says, e.g. a rendered silhouette.
    std::vector<rgb8> frame_with_mask(const std::vector<std::uint8_t>& mask, double noise = 2.0, rgb8 colour = {200, 40, 40}) {
        std::normal_distribution<double> nd(0.0, noise);
        std::vector<rgb8> f(bg_);
        for (std::size_t i = 0; i < f.size() && i < mask.size(); ++i) {
            rgb8& p = f[i];
            if (mask[i]) p = rgb8{colour.r, static_cast<std::uint8_t>(colour.g + i % 7), colour.b};
            p = rgb8{clamp(p.r + static_cast<int>(nd(rng_))), clamp(p.g + static_cast<int>(nd(rng_))),
                     clamp(p.b + static_cast<int>(nd(rng_)))};
        }
        return f;
    }

    rgb_view view(const std::vector<rgb8>& f) const { return {f.data(), w_, h_}; }

private:
    static std::uint8_t clamp(int v) { return static_cast<std::uint8_t>(std::clamp(v, 0, 255)); }
    int w_, h_;
    std::mt19937 rng_;
    std::vector<rgb8> bg_;
};

struct pr {
    double precision = 0, recall = 0;
};

/// Precision and recall of `mask` (nonzero = foreground) against the union of `truth` rectangles.
inline pr score(const std::vector<std::uint8_t>& mask, int w, int h, const std::vector<rect>& truth) {
    double tp = 0, fp = 0, fn = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            bool t = false;
            for (const rect& r : truth) t = t || r.contains(x, y);
            const bool m = mask[static_cast<std::size_t>(y * w + x)] != 0;
            tp += (m && t) ? 1 : 0;
            fp += (m && !t) ? 1 : 0;
            fn += (!m && t) ? 1 : 0;
        }
    return {tp + fp > 0 ? tp / (tp + fp) : 1.0, tp + fn > 0 ? tp / (tp + fn) : 1.0};
}

/// Everything one needs to segment W x H frames: model, workspaces, mask.
struct segmenter {
    int w, h;
    std::vector<background_pixel> model;
    std::vector<std::byte> fg_mem;
    foreground_workspace ws;
    std::vector<std::uint8_t> mask;

    segmenter(int width, int height)
        : w(width), h(height), model(static_cast<std::size_t>(width * height)),
          fg_mem(foreground_workspace::required_bytes(width, height)), ws(fg_mem, width, height),
          mask(static_cast<std::size_t>(width * height)) {}

    mutable_background_view model_view() { return {model.data(), w, h}; }

    foreground_result run(rgb_view frame, const foreground_options& o = {}) {
        return segment_foreground(frame, background_view(model.data(), w, h), ws, mutable_mask_view(mask.data(), w, h), o);
    }
};

} // namespace silo::test
