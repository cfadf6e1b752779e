// silo/pipeline/clip_masks.hpp - the masks of a clip, kept run-length coded.
//
// WHY: the batch pipeline looks at every frame's mask again after the chain (calibration, the
// second pass, the fit, refinement, IoU and overlays).  A silhouette is a few runs a row, so a clip
// of 320 x 240 masks costs a few KB a frame instead of 77 KB.  Allocates (the pipeline layer).
#pragma once

#include "silo/base/image_view.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace silo::pipeline {

class clip_masks {
public:
    void reset(int width, int height) {
        width_ = width;
        height_ = height;
        runs_.clear();
        buffer_.assign(std::size_t(width) * std::size_t(height), 0);
    }
    /// Keep `m` (0: background; anything else: the person) as the next frame's mask.
    void add(mask_view m) {
        runs_.emplace_back();
        std::vector<std::uint32_t>& runs = runs_.back();
        bool on = false;
        std::uint32_t len = 0;
        for (int y = 0; y < m.height; ++y)
            for (int x = 0; x < m.width; ++x) {
                if ((m.at(x, y) != 0) != on) {
                    runs.push_back(len);
                    on = !on;
                    len = 0;
                }
                ++len;
            }
        runs.push_back(len);
    }
    /// Frame f's mask (0 or 255) decoded into `out` (width x height bytes).
    void decode(std::size_t f, std::vector<std::uint8_t>& out) const {
        out.resize(std::size_t(width_) * std::size_t(height_));
        std::size_t i = 0;
        bool on = false;
        for (const std::uint32_t len : runs_[f]) {
            std::fill_n(out.begin() + std::ptrdiff_t(i), len, std::uint8_t(on ? 255 : 0));
            i += len;
            on = !on;
        }
    }
    /// Frame f's mask in the object's own buffer: valid until the next call.
    mask_view operator[](std::size_t f) const {
        decode(f, buffer_);
        return {buffer_.data(), width_, height_};
    }
    std::size_t size() const { return runs_.size(); }
    int width() const { return width_; }
    int height() const { return height_; }

private:
    int width_ = 0, height_ = 0;
    std::vector<std::vector<std::uint32_t>> runs_;
    mutable std::vector<std::uint8_t> buffer_;
};

} // namespace silo::pipeline
