// silo/base/mask_ring.hpp - the masks of the last N frames, one bit a pixel, in caller storage.
//
// What: a streaming stage that needs a frame's mask again later (the online body pass fits each
//   pose to its mask once the chain has committed it, a delay after the frame arrived, and
//   calibrates on the first seconds' masks) keeps them here.  A bit a pixel: 9.6 KB for a
//   320 x 240 mask, against 77 KB as bytes.  Each frame also keeps whether its silhouette
//   touches the image's edge (a cut figure is no use for calibrating a body).
// Input -> output: push(mask) for frames 0, 1, 2, ...; unpack(frame) gives 0/255 bytes back for any
//   of the last capacity() frames.
// Memory: storage_bytes(width, height, frames) caller bytes; nothing allocated.
// Errors: reset() false when the storage is too small; unpack() false for a frame no longer (or
//   not yet) held.
#pragma once

#include "silo/base/image_view.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace silo {

class mask_ring {
public:
    /// Bytes of one packed mask (whole 64-bit words, so rows pack without a branch per pixel).
    static constexpr std::size_t frame_bytes(int width, int height) noexcept {
        const std::size_t px = static_cast<std::size_t>(width > 0 ? width : 0) * static_cast<std::size_t>(height > 0 ? height : 0);
        return (px + 63) / 64 * 8;
    }
    /// Bytes of storage for `frames` masks of width x height (and each one's flags).
    static constexpr std::size_t storage_bytes(int width, int height, std::size_t frames) noexcept {
        return 64 + frames * (frame_bytes(width, height) + 1);
    }

    bool reset(std::span<std::byte> storage, int width, int height, std::size_t frames) noexcept {
        if (width <= 0 || height <= 0 || frames == 0 || storage.size() < storage_bytes(width, height, frames)) return false;
        w_ = width;
        h_ = height;
        n_ = frames;
        fb_ = frame_bytes(width, height);
        const auto v = reinterpret_cast<std::uintptr_t>(storage.data());
        bits_ = reinterpret_cast<std::uint8_t*>(storage.data() + ((64 - v % 64) % 64));
        flags_ = bits_ + n_ * fb_;
        pushed_ = 0;
        return true;
    }

    /// Keep the next frame's mask (nonzero = person).  @return false for a mask of another size
    bool push(mask_view m) noexcept {
        if (m.width != w_ || m.height != h_ || !m.is_valid()) return false;
        std::uint8_t* out = bits_ + (pushed_ % n_) * fb_;
        std::memset(out, 0, fb_);
        std::size_t i = 0;
        bool edge = false;
        for (int y = 0; y < h_; ++y) {
            const std::uint8_t* r = m.row(y);
            for (int x = 0; x < w_; ++x, ++i)
                if (r[x]) out[i >> 3] |= static_cast<std::uint8_t>(1u << (i & 7));
            if (y == 0 || y == h_ - 1) {
                for (int x = 0; x < w_ && !edge; ++x) edge = r[x] != 0;
            } else {
                edge = edge || r[0] != 0 || r[w_ - 1] != 0;
            }
        }
        flags_[pushed_ % n_] = edge ? 1 : 0;
        ++pushed_;
        return true;
    }

    /// Is frame f among the ones held?
    bool holds(std::size_t f) const noexcept { return f < pushed_ && f + n_ >= pushed_; }
    /// Frame f's mask as 0/255 bytes into `out` (width x height, its own stride).
    bool unpack(std::size_t f, mutable_mask_view out) const noexcept {
        if (!holds(f) || out.width != w_ || out.height != h_) return false;
        const std::uint8_t* in = bits_ + (f % n_) * fb_;
        std::size_t i = 0;
        for (int y = 0; y < h_; ++y) {
            std::uint8_t* r = out.row(y);
            for (int x = 0; x < w_; ++x, ++i) r[x] = (in[i >> 3] >> (i & 7)) & 1u ? 255 : 0;
        }
        return true;
    }
    /// Does frame f's silhouette touch the image's edge?  (false for a frame not held)
    bool touches_edge(std::size_t f) const noexcept { return holds(f) && flags_[f % n_] != 0; }

    std::size_t frames_pushed() const noexcept { return pushed_; }
    std::size_t capacity() const noexcept { return n_; }
    int width() const noexcept { return w_; }
    int height() const noexcept { return h_; }

private:
    int w_ = 0, h_ = 0;
    std::size_t n_ = 0, fb_ = 0, pushed_ = 0;
    std::uint8_t* bits_ = nullptr;
    std::uint8_t* flags_ = nullptr;
};

} // namespace silo
