// silo/segment/frame_segmenter.hpp - the per-frame segmentation steps, once: the prior of still
// pixels (or the tracker's silhouette), the graph cut against the background model, the model's
// update without the held silhouette, and the person picked from the components (paper §2.1).
//
//   frame_segmenter s;
//   s.reset(storage, width, height, options);      // storage: required_bytes(width, height, options)
//   [write s.model() and s.adopt(), for a model estimated elsewhere: a plate, a batch estimate]
//   foreground_result r = s.segment(frame, mask);  // one call a frame; the model starts from the
//                                                 // first frame unless adopted
//
// WHY one piece: silo::frame_tracker (the online object, include/silo/track) and the batch
// pipeline's segmentation (pipeline/include/silo/pipeline/segmentation.hpp) ran the same steps in
// two copies; a change to one could silently leave the other behind.  Both now call this.
// Input -> output: an RGB frame -> a W x H mask (0 / 255, the person only).  Memory:
// caller-owned storage (model, workspaces, prior, selector), no allocation, noexcept.
#pragma once

#include "silo/base/storage_carver.hpp"
#include "silo/segment/background_model.hpp"
#include "silo/segment/color.hpp"
#include "silo/segment/foreground.hpp"
#include "silo/segment/online_background.hpp"
#include "silo/segment/person_selection.hpp"
#include "silo/segment/silhouette_prior.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <new>
#include <span>

namespace silo {

struct frame_segmenter_options {
    foreground_options foreground{};  ///< threshold, graph cut, keep (largest: the person selector's)
    online_background_options background{};
    silhouette_prior_options prior{}; ///< still pixels and the held silhouette (silhouette_prior.hpp)
    bool use_prior = true;            ///< the prior of still pixels (the tracker's silhouette is used whenever given)
    bool hold = true;                 ///< the model does not learn the last silhouette, grown by prior.radius
    bool learn = true;                ///< the model learns from every frame (false: a fixed plate)
};

class frame_segmenter {
public:
    static constexpr std::size_t align = 64;

    /// Bytes reset() needs.
    static constexpr std::size_t required_bytes(int w, int h, const frame_segmenter_options& o = {}) noexcept {
        const std::size_t n = static_cast<std::size_t>(w > 0 ? w : 0) * static_cast<std::size_t>(h > 0 ? h : 0);
        std::size_t b = 5 * align + n * (sizeof(background_pixel) + sizeof(ycc8));
        b += foreground_workspace::required_bytes(w, h);
        b += silhouette_prior::required_bytes(w, h) + person_selector::required_bytes(w, h);
        if (o.background.absorb_frames > 0) b += align + n * sizeof(std::uint16_t);
        return b;
    }

    /// Lay out the storage; the model is empty until the first frame (or a model written and adopted).
    // Not inlined: inlined into frame_tracker::init of a firmware that does not segment (its arena
    // has no room for this), GCC's -Wstringop-overflow sees the clears past the arena's end on a
    // path the size check above never lets through.
    [[gnu::noinline]] bool reset(std::span<std::byte> storage, int w, int h, const frame_segmenter_options& o) noexcept {
        if (w <= 0 || h <= 0 || storage.size() < required_bytes(w, h, o)) return false;
        w_ = w;
        h_ = h;
        o_ = o;
        const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
        storage_carver carve(storage);
        auto take = [&](std::size_t bytes) { return carve.take(bytes, align); };
        model_ = reinterpret_cast<background_pixel*>(take(n * sizeof(background_pixel)));
        for (std::size_t i = 0; i < n; ++i) new (model_ + i) background_pixel{};
        ycc_ = reinterpret_cast<ycc8*>(take(n * sizeof(ycc8)));
        const std::size_t fb = foreground_workspace::required_bytes(w, h);
        if (!ws_.reset({take(fb), fb}, w, h)) return false;
        const std::size_t pb = silhouette_prior::required_bytes(w, h), sb = person_selector::required_bytes(w, h);
        if (!prior_.reset({take(pb), pb}, w, h, o.prior) || !selector_.reset({take(sb), sb}, w, h)) return false;
        // Every component comes out of the cut; the selector picks the person (keep largest: the
        // one who continues last frame's, split from anyone touching them).
        keep_ = o.foreground.keep;
        o_.foreground.keep = keep_mode::all;
        min_area_ = o.foreground.min_area > 0 ? o.foreground.min_area
                                              : std::max(1, static_cast<int>(o.foreground.min_area_fraction * static_cast<float>(n)));
        std::span<std::uint16_t> counters;
        if (o.background.absorb_frames > 0) counters = {reinterpret_cast<std::uint16_t*>(take(n * sizeof(std::uint16_t))), n};
        if (carve.overflowed()) return false;
        bg_ = online_background(model(), o.background, counters);
        started_ = external_prior_ = false;
        return true;
    }

    /// The background model: write it (a plate, a batch estimate) and adopt() it before the first frame.
    mutable_background_view model() const noexcept { return {model_, w_, h_}; }
    void adopt() noexcept {
        bg_.adopt();
        started_ = true;
    }
    bool started() const noexcept { return started_; }

    /// The tracker's silhouette of the frame segmented last (W x H, nonzero inside): the next frame's
    /// prior, grown by a few pixels, in place of the prior of still pixels.
    void set_external_prior(mask_view fitted) noexcept { external_prior_ = prior_.set_external(fitted); }

    /// One frame: its mask into `out` (0 / 255; the person only with keep largest).  The result's
    /// status says whether the cut ran; area, kept and empty describe the person selected.
    foreground_result segment(rgb_view frame, mutable_mask_view out) noexcept {
        if (!started_) {
            bg_.start(frame, mutable_ycc_view(ycc_, w_, h_));
            started_ = true;
        }
        const mask_view prior = external_prior_ || o_.use_prior ? prior_.prior() : mask_view{};
        external_prior_ = false;
        foreground_result fr = segment_foreground(frame, model(), ws_, out, o_.foreground, prior);
        if (!fr) return fr;
        prior_.update(mask_view(out));
        if (o_.learn) bg_.update(ws_, o_.hold ? prior_.hold() : mask_view{});
        if (keep_ == keep_mode::largest) {
            last_selection_ = selector_.select(out, keep_, min_area_);
            fr.area = last_selection_.selected;
            fr.kept = last_selection_.selected > 0 ? 1 : 0;
            fr.empty = last_selection_.selected == 0;
        }
        return fr;
    }

    /// What the person selection did with the last frame (blobs, splits, the selected area).
    const person_selection_result& last_selection() const noexcept { return last_selection_; }
    /// The cut's options as segment() runs them (keep: all components; the selector picks).
    const foreground_options& cut_options() const noexcept { return o_.foreground; }
    /// The cut's workspace (free between segment() calls: a batch estimate may use it).
    foreground_workspace& workspace() noexcept { return ws_; }

private:
    int w_ = 0, h_ = 0;
    frame_segmenter_options o_{};
    background_pixel* model_ = nullptr;
    ycc8* ycc_ = nullptr;
    foreground_workspace ws_{};
    online_background bg_{};
    silhouette_prior prior_{};
    person_selector selector_{};
    person_selection_result last_selection_{};
    keep_mode keep_ = keep_mode::largest;
    int min_area_ = 1;
    bool started_ = false, external_prior_ = false;
};

} // namespace silo
