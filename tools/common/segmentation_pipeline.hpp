// tools/common/segmentation_pipeline.hpp - the video -> silhouette stage that
// silo-segment and silo-track share (paper §2.1): open the input as frames,
// build the background model (batch, online, or a plate), then give one 0/255
// mask per frame (foreground by graph cut, largest component).
//
// WHY here and not in each tool: both tools take the same background options
// with the same meaning and the same checks (frame-size limit, inputs that can
// be read only once), so they parse and run them through this one piece; the
// options themselves are in segmentation_options.hpp.
#pragma once

#include "common/cli.hpp"
#include "common/segmentation_options.hpp"

#include "silo/io/frame_source.hpp"
#include "silo/segment/background_model.hpp"
#include "silo/segment/foreground.hpp"
#include "silo/segment/online_background.hpp"
#include "silo/segment/person_selection.hpp"
#include "silo/segment/silhouette_prior.hpp"
#include "silo/segment/two_pass_background.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <span>
#include <string>
#include <system_error>
#include <vector>

#include <time.h>

namespace silo::cli {

/// Timings are CPU time of this thread, so they mean "on one core" even on a loaded machine.
inline double thread_seconds() {
    timespec ts{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct segmentation_timings {
    double decode = 0, model = 0, segment = 0;
};

inline silo::rgb_view view_of(const silo::io::frame& f) {
    return {reinterpret_cast<const silo::rgb8*>(f.rgb.data()), f.width, f.height};
}

inline std::string megabytes(std::size_t bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f MB", static_cast<double>(bytes) / 1e6);
    return buf;
}

inline std::string frame_size_error(const silo::io::frame& f, int w, int h) {
    return "frame " + std::to_string(f.number) + " is " + std::to_string(f.width) + " x " + std::to_string(f.height) +
           ", expected " + std::to_string(w) + " x " + std::to_string(h);
}

/// Open INPUT with the frame-size checks; the first frame is decoded (and the source rewound)
/// before anything sized by the header is allocated, so a short file declaring a huge frame fails
/// here.  @return 0 or the exit code of an error (already printed)
inline int open_checked_frame_source(std::string_view tool, const std::string& input, const segmentation_options& a,
                                     std::unique_ptr<silo::io::frame_source>& src) {
    silo::io::parse_result r = silo::io::open_frame_source(input, src, frame_source_options_for(a));
    if (!r) return fail(tool, r.description());
    const int w = src->width(), h = src->height();
    const std::string input_name = input == "-" ? std::string("<stdin>") : input;
    if (w <= 0 || h <= 0) return fail(tool, input_name + ": the input has no frame size");
    if (silo::foreground_workspace::required_bytes(w, h) == 0 || static_cast<std::size_t>(w) * static_cast<std::size_t>(h) > max_frame_pixels)
        return fail(tool, input_name + ": frames of " + std::to_string(w) + " x " + std::to_string(h) + " are too large (limit 16 Mpixel)",
                    "scale the video down first, e.g. ffmpeg -i IN -vf scale=1920:-2 OUT");
    if (src->can_rewind()) {
        silo::io::frame probe;
        bool got = false;
        r = src->next(probe, got);
        if (!r) return fail(tool, r.description());
        if (!got) return fail(tool, input_name + ": no frames to segment");
        r = src->rewind();
        if (!r) return fail(tool, r.description());
    }
    return 0;
}

/// Skip the first `start` frames of `src`.  @return 0 or an error's exit code
inline int skip_frames(std::string_view tool, silo::io::frame_source& src, long long start) {
    if (start <= 0) return 0;
    std::int64_t skipped = 0;
    const silo::io::parse_result r = src.skip(start, skipped);
    if (!r) return fail(tool, r.description());
    return 0;
}

/// INPUT -> background model -> one mask per next() call.
class segmentation_pipeline {
public:
    /// Open INPUT and build the background (batch and plate modes read their frames here).
    /// @return 0 or the exit code of an error (already printed)
    int open(std::string_view tool, const std::string& input, const segmentation_options& a, bool quiet) {
        tool_ = tool;
        opt_ = a;
        input_ = input;
        input_name_ = input == "-" ? std::string("<stdin>") : input;
        if (int rc = open_checked_frame_source(tool, input, a, src_)) return rc;
        w_ = src_->width();
        h_ = src_->height();
        mode_ = a.mode;
        // auto is online: over the shared clips it measured as well as batch where people keep walking,
        // and much better where someone stands for over half of the clip (the batch median is then
        // that person; docs/segmentation.md).
        if (mode_ == background_mode::auto_) mode_ = background_mode::online;
        if ((mode_ == background_mode::batch || mode_ == background_mode::plate_frames) && !src_->can_rewind())
            return fail(tool, std::string(mode_ == background_mode::batch ? "--background batch" : "--plate-frames") +
                                  " reads the input twice, and " + src_->description() + " can be read only once",
                        "use --background online or --background plate:PATH");
        const bool adapt = a.adapt >= 0 ? a.adapt == 1 : (mode_ == background_mode::plate_file || mode_ == background_mode::plate_frames);
        learn_online_ = mode_ == background_mode::online || adapt;
        const std::size_t n = pixels();
        model_.assign(n, silo::background_pixel{});
        const silo::mutable_background_view model_view(model_.data(), w_, h_);
        fo_ = a.fg;
        if (a.min_area_pct >= 0) {
            fo_.min_area = 0;
            fo_.min_area_fraction = a.min_area_pct / 100.0f;
        }
        fg_mem_.assign(silo::foreground_workspace::required_bytes(w_, h_), std::byte{});
        ws_ = std::make_unique<silo::foreground_workspace>(fg_mem_, w_, h_);
        prior_mem_.assign(silo::silhouette_prior::required_bytes(w_, h_), std::byte{});
        prior_.reset(prior_mem_, w_, h_, a.prior);
        selector_mem_.assign(silo::person_selector::required_bytes(w_, h_), std::byte{});
        selector_.reset(selector_mem_, w_, h_);
        // Every component comes out of the cut; the selector picks the person (keep largest).
        keep_ = fo_.keep;
        fo_.keep = silo::keep_mode::all;
        min_area_ = fo_.min_area > 0 ? fo_.min_area
                                     : std::max(1, static_cast<int>(fo_.min_area_fraction * static_cast<float>(pixels())));
        if (mode_ != background_mode::online)
            if (int rc = estimate_background(quiet)) return rc;
        if (int rc = skip_frames(tool, *src_, a.start)) return rc;
        counters_.assign(a.online.absorb_frames > 0 ? n : 0, 0);
        ob_ = std::make_unique<silo::online_background>(model_view, a.online, counters_);
        if (mode_ != background_mode::online) ob_->adopt();
        scratch_.assign(n, silo::ycc8{});
        first_ = true;
        return 0;
    }

    /// Next frame and its mask (w x h bytes, 0/255).  `got` is false at the end (or after --frames).
    /// @return 0 or the exit code of an error (already printed)
    int next(silo::io::frame& f, std::span<std::uint8_t> mask, bool& got, silo::foreground_result& fr) {
        got = false;
        if (opt_.frames > 0 && done_ >= opt_.frames) return 0;
        double t0 = thread_seconds();
        const silo::io::parse_result r = src_->next(f, got);
        t_.decode += thread_seconds() - t0;
        if (!r) return fail(tool_, r.description());
        if (!got) return 0;
        if (f.width != w_ || f.height != h_) return fail(tool_, frame_size_error(f, w_, h_));
        t0 = thread_seconds();
        const silo::mutable_background_view model_view(model_.data(), w_, h_);
        if (first_ && mode_ == background_mode::online) ob_->start(view_of(f), silo::mutable_ycc_view(scratch_.data(), w_, h_));
        first_ = false;
        // The prior: where the tracker saw the person last frame (set_prior), else the pixels of
        // someone standing still (the self prior), else none.
        const silo::mask_view prior = external_prior_ || opt_.use_prior ? prior_.prior() : silo::mask_view{};
        external_prior_ = false;
        const silo::mutable_mask_view out(mask.data(), w_, h_);
        fr = silo::segment_foreground(view_of(f), model_view, *ws_, out, fo_, prior);
        if (!fr) return fail(tool_, std::string("segmentation failed: ") + silo::to_string(fr.status));
        prior_.update(silo::mask_view(out));
        if (learn_online_) ob_->update(*ws_, opt_.hold ? prior_.hold() : silo::mask_view{});
        // One person (keep largest): the one who continues last frame's, split off anyone touching them.
        if (keep_ == silo::keep_mode::largest) {
            last_selection_ = selector_.select(out, keep_, min_area_);
            fr.area = last_selection_.selected;
            fr.kept = last_selection_.selected > 0 ? 1 : 0;
            fr.empty = last_selection_.selected == 0;
        }
        t_.segment += thread_seconds() - t0;
        ++done_;
        return 0;
    }

    /// The feedback hook (silo-track --feedback): the silhouette the tracker fitted to the frame the
    /// last next() gave (W x H, nonzero inside).  The next frame is segmented with it, grown by a few
    /// pixels, as its prior (segment_foreground's lower threshold there), in place of the self prior.
    void set_prior(silo::mask_view fitted) { external_prior_ = prior_.set_external(fitted); }

    /// Frames the segmentation will give when known in advance (for progress bars), else -1.
    std::int64_t expected_frames() const {
        std::int64_t total = batch_frames_ > 0 && mode_ == background_mode::batch ? batch_frames_ : src_->frame_count();
        if (total >= 0 && mode_ != background_mode::batch) total = std::max<std::int64_t>(0, total - opt_.start);
        if (opt_.frames > 0 && (total < 0 || total > opt_.frames)) total = opt_.frames;
        return total;
    }

    int width() const { return w_; }
    int height() const { return h_; }
    std::size_t pixels() const { return static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_); }
    silo::io::frame_source& source() { return *src_; }
    const std::string& input_name() const { return input_name_; }
    background_mode mode() const { return mode_; }
    bool learns_online() const { return learn_online_; }
    const segmentation_timings& timings() const { return t_; }
    /// What the person selection did with the last frame (blobs, splits, the selected area).
    const silo::person_selection_result& last_selection() const { return last_selection_; }
    const char* mode_name() const {
        return mode_ == background_mode::batch        ? "batch"
               : mode_ == background_mode::online     ? "online"
               : mode_ == background_mode::plate_file ? "plate"
                                                      : "plate-frames";
    }

private:
    // Feed frames (at most `limit`, all when < 0) to the batch estimator; when the number of frames
    // is known, frames between samples are skipped, not decoded.
    int sample_frames(silo::io::frame_source& src, long long limit, long long expected, silo::batch_background& bb,
                      long long& read, const std::string& label, bool quiet) {
        silo::io::frame f;
        read = 0;
        if (expected >= 0) bb.expect_frames(static_cast<long>(expected));
        progress bar(label, expected > 0 ? static_cast<std::size_t>(expected) : 0, quiet);
        for (;;) {
            if (limit >= 0 && read >= limit) break;
            const double t0 = thread_seconds();
            if (!bb.wants_next()) {
                std::int64_t skipped = 0;
                const silo::io::parse_result r = src.skip(1, skipped);
                t_.decode += thread_seconds() - t0;
                if (!r) return fail(tool_, r.description());
                if (skipped == 0) break;
                bb.pass();
                ++read;
                bar.update(static_cast<std::size_t>(read));
                continue;
            }
            bool got = false;
            const silo::io::parse_result r = src.next(f, got);
            t_.decode += thread_seconds() - t0;
            if (!r) return fail(tool_, r.description());
            if (!got) break;
            if (f.width != bb.width() || f.height != bb.height()) return fail(tool_, frame_size_error(f, bb.width(), bb.height()));
            const double t1 = thread_seconds();
            bb.add(view_of(f));
            t_.model += thread_seconds() - t1;
            ++read;
            bar.update(static_cast<std::size_t>(read));
        }
        bar.finish();
        return 0;
    }

    int estimate_background(bool quiet) {
        std::unique_ptr<silo::io::frame_source> plate_src;
        silo::io::frame_source* from = src_.get();
        long long limit = -1;
        if (mode_ == background_mode::plate_file) {
            const silo::io::parse_result r = silo::io::open_frame_source(opt_.plate, plate_src, frame_source_options_for(opt_));
            if (!r) return fail(tool_, "background plate: " + r.description());
            if (plate_src->width() != w_ || plate_src->height() != h_)
                return fail(tool_, "background plate " + opt_.plate + " is " + std::to_string(plate_src->width()) + " x " +
                                       std::to_string(plate_src->height()) + " but " + input_ + " is " + std::to_string(w_) +
                                       " x " + std::to_string(h_));
            from = plate_src.get();
        } else {
            if (int rc = skip_frames(tool_, *src_, opt_.start)) return rc;
            limit = mode_ == background_mode::plate_frames ? opt_.plate_frames : opt_.frames;
        }
        // Unless --samples says otherwise, large frames keep fewer samples, to stay under 512 MB.
        int samples = opt_.samples;
        constexpr std::size_t budget = std::size_t{512} << 20;
        while (!opt_.samples_given && samples > 8 && silo::batch_background::required_bytes(w_, h_, samples) > budget) samples -= 2;
        const std::size_t bytes = silo::batch_background::required_bytes(w_, h_, samples);
        std::vector<std::byte> mem(bytes);
        silo::batch_background bb(mem, w_, h_, samples);
        if (!quiet)
            std::fprintf(stderr, "%.*s: %s background: keeping up to %d sampled frames in memory (%s)\n", int(tool_.size()),
                         tool_.data(), mode_name(), bb.capacity(), megabytes(bytes).c_str());
        long long expected = from->frame_count();
        if (expected >= 0 && from == src_.get()) expected = std::max(0LL, expected - opt_.start);
        if (limit >= 0 && (expected < 0 || expected > limit)) expected = limit;
        if (from->frame_count() < 0) expected = -1; // unknown length (video): decode every frame
        if (int rc = sample_frames(*from, limit, expected, bb, batch_frames_,
                                   mode_ == background_mode::plate_file ? "plate" : "background", quiet))
            return rc;
        if (batch_frames_ == 0)
            return fail(tool_, (mode_ == background_mode::plate_file ? opt_.plate : input_) + ": no frames to build the background from");
        const double t0 = thread_seconds();
        std::vector<std::uint8_t> scratch(pixels());
        const silo::two_pass_result tp =
            silo::estimate_two_pass(bb, silo::mutable_background_view(model_.data(), w_, h_), opt_.batch, fo_, opt_.two_pass,
                                    *ws_, silo::mutable_mask_view(scratch.data(), w_, h_));
        const silo::batch_estimate_result& est = tp.estimate;
        t_.model += thread_seconds() - t0;
        if (!est) return fail(tool_, std::string("background estimate failed: ") + silo::to_string(est.status));
        if (!quiet)
            std::fprintf(stderr, "%.*s: background from %d of %lld frames; %d ghost blobs repaired (%d pixels)\n",
                         int(tool_.size()), tool_.data(), est.samples, batch_frames_, est.ghosts, est.repaired_pixels);
        if (mode_ != background_mode::plate_file) {
            const silo::io::parse_result r = src_->rewind();
            if (!r) return fail(tool_, r.description());
        }
        return 0;
    }

    std::string_view tool_;
    segmentation_options opt_;
    std::string input_, input_name_;
    std::unique_ptr<silo::io::frame_source> src_;
    int w_ = 0, h_ = 0;
    background_mode mode_ = background_mode::auto_;
    bool learn_online_ = false, first_ = true;
    long long batch_frames_ = 0, done_ = 0;
    segmentation_timings t_;
    silo::foreground_options fo_{};
    std::vector<silo::background_pixel> model_;
    std::vector<std::byte> fg_mem_;
    std::unique_ptr<silo::foreground_workspace> ws_;
    std::vector<std::uint16_t> counters_;
    std::unique_ptr<silo::online_background> ob_;
    std::vector<silo::ycc8> scratch_;
    std::vector<std::byte> prior_mem_, selector_mem_;
    silo::person_selector selector_;
    silo::person_selection_result last_selection_{};
    silo::keep_mode keep_ = silo::keep_mode::largest;
    int min_area_ = 1;
    silo::silhouette_prior prior_;
    bool external_prior_ = false;
};

} // namespace silo::cli
