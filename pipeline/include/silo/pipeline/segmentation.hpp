// silo/pipeline/segmentation.hpp - the video -> silhouette stage (paper §2.1) over a clip: open
// the input as frames, build the background model (batch, online, or a plate), then give one 0/255
// mask a frame (foreground by graph cut, the person selected).
//
// WHY in the pipeline layer: silo-segment, silo-track and applications (examples/track-video) run
// the same steps with the same meaning and the same checks (frame-size limit, inputs that can be
// read only once).  The work is the core's (silo/segment/); this holds the clip's buffers (it
// allocates once, at open) and runs the stages in order.  The tools parse the options
// (tools/common/segmentation_pipeline.hpp) and print what this reports.
#pragma once

#include "silo/pipeline/stage_messages.hpp"

#include "silo/io/frame_source.hpp"
#include "silo/segment/background_model.hpp"
#include "silo/segment/foreground.hpp"
#include "silo/segment/frame_segmenter.hpp"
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
#include <vector>

#include <time.h>

namespace silo::pipeline {

/// Where the background comes from: auto is online (docs/segmentation.md).
enum class background_mode { auto_, batch, online, plate_file, plate_frames };

// Frames over 16 Mpixel are refused: the segmentation keeps about 100 bytes a pixel
// (foreground workspace, background model, batch samples), so this bounds the memory a
// declared frame size can ask for at under 2 GB.  4K UHD (8.3 Mpixel) is well inside.
constexpr std::size_t max_frame_pixels = std::size_t{1} << 24;

/// The segmentation's options (silo-segment's and silo-track's background options).
struct segmentation_options {
    std::string plate, ffmpeg;
    background_mode mode = background_mode::auto_;
    long long plate_frames = 0;
    int adapt = -1; // -1 default, 0 no, 1 yes
    int samples = 64;
    bool samples_given = false;
    long long start = 0, frames = -1;
    float min_area_pct = -1;
    silo::foreground_options fg{};
    silo::batch_background_options batch{};
    silo::online_background_options online{};
    silo::two_pass_options two_pass{};
    silo::silhouette_prior_options prior{};
    bool use_prior = true;
    bool hold = true; // the online model does not learn the silhouette grown by the prior's radius
};

/// Options for opening any INPUT as frames, with the frame-size limit.
inline silo::io::frame_source_options frame_source_options_for(const segmentation_options& a) {
    silo::io::frame_source_options so;
    const char* env = a.ffmpeg.empty() ? std::getenv("SILO_FFMPEG") : nullptr;
    so.ffmpeg = !a.ffmpeg.empty() ? a.ffmpeg : env && *env ? env : "ffmpeg"; // (as the tools' finish_segmentation_options)
    so.image.max_pixels = max_frame_pixels;
    return so;
}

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
/// here.
inline bool open_checked_frame_source(const std::string& input, const segmentation_options& a,
                                      std::unique_ptr<silo::io::frame_source>& src, pipeline_error& error) {
    silo::io::parse_result r = silo::io::open_frame_source(input, src, frame_source_options_for(a));
    if (!r) return error.set(r.description());
    const int w = src->width(), h = src->height();
    const std::string input_name = input == "-" ? std::string("<stdin>") : input;
    if (w <= 0 || h <= 0) return error.set(input_name + ": the input has no frame size");
    if (silo::foreground_workspace::required_bytes(w, h) == 0 || static_cast<std::size_t>(w) * static_cast<std::size_t>(h) > max_frame_pixels)
        return error.set(input_name + ": frames of " + std::to_string(w) + " x " + std::to_string(h) + " are too large (limit 16 Mpixel)",
                    "scale the video down first, e.g. ffmpeg -i IN -vf scale=1920:-2 OUT");
    if (src->can_rewind()) {
        silo::io::frame probe;
        bool got = false;
        r = src->next(probe, got);
        if (!r) return error.set(r.description());
        if (!got) return error.set(input_name + ": no frames to segment");
        r = src->rewind();
        if (!r) return error.set(r.description());
    }
    return true;
}

/// Skip the first `start` frames of `src`.
inline bool skip_frames(silo::io::frame_source& src, long long start, pipeline_error& error) {
    if (start <= 0) return true;
    std::int64_t skipped = 0;
    const silo::io::parse_result r = src.skip(start, skipped);
    if (!r) return error.set(r.description());
    return true;
}

/// INPUT -> background model -> one mask per next() call.
class segmentation_pipeline {
public:
    /// Open INPUT and build the background (batch and plate modes read their frames here).
    bool open(const std::string& input, const segmentation_options& a, const stage_messages& messages, pipeline_error& error) {
        messages_ = messages;
        opt_ = a;
        input_ = input;
        input_name_ = input == "-" ? std::string("<stdin>") : input;
        if (!open_checked_frame_source(input, a, src_, error)) return false;
        w_ = src_->width();
        h_ = src_->height();
        mode_ = a.mode;
        // auto is online: over the shared clips it measured as well as batch where people keep walking,
        // and much better where someone stands for over half of the clip (the batch median is then
        // that person; docs/segmentation.md).
        if (mode_ == background_mode::auto_) mode_ = background_mode::online;
        if ((mode_ == background_mode::batch || mode_ == background_mode::plate_frames) && !src_->can_rewind())
            return error.set(std::string(mode_ == background_mode::batch ? "--background batch" : "--plate-frames") +
                                  " reads the input twice, and " + src_->description() + " can be read only once",
                        "use --background online or --background plate:PATH");
        const bool adapt = a.adapt >= 0 ? a.adapt == 1 : (mode_ == background_mode::plate_file || mode_ == background_mode::plate_frames);
        learn_online_ = mode_ == background_mode::online || adapt;
        // The per-frame steps are the core's (silo/segment/frame_segmenter.hpp), as frame_tracker's.
        silo::frame_segmenter_options so;
        so.foreground = a.fg;
        if (a.min_area_pct >= 0) {
            so.foreground.min_area = 0;
            so.foreground.min_area_fraction = a.min_area_pct / 100.0f;
        }
        so.background = a.online;
        so.prior = a.prior;
        so.use_prior = a.use_prior;
        so.hold = a.hold;
        so.learn = mode_ == background_mode::online || adapt;
        segmenter_mem_.assign(silo::frame_segmenter::required_bytes(w_, h_, so), std::byte{});
        if (!segmenter_.reset(segmenter_mem_, w_, h_, so)) return error.set("internal error: cannot lay out the segmentation");
        learn_online_ = so.learn;
        if (mode_ != background_mode::online) {
            if (!estimate_background(error)) return false;
            segmenter_.adopt();
        }
        if (!skip_frames(*src_, a.start, error)) return false;
        return true;
    }

    /// Next frame and its mask (w x h bytes, 0/255).  `got` is false at the end (or after --frames).
    bool next(silo::io::frame& f, std::span<std::uint8_t> mask, bool& got, silo::foreground_result& fr, pipeline_error& error) {
        got = false;
        if (opt_.frames > 0 && done_ >= opt_.frames) return true;
        double t0 = thread_seconds();
        const silo::io::parse_result r = src_->next(f, got);
        t_.decode += thread_seconds() - t0;
        if (!r) return error.set(r.description());
        if (!got) return true;
        if (f.width != w_ || f.height != h_) return error.set(frame_size_error(f, w_, h_));
        t0 = thread_seconds();
        // The prior: where the tracker saw the person last frame (set_prior), else the pixels of
        // someone standing still (the self prior), else none.
        fr = segmenter_.segment(view_of(f), silo::mutable_mask_view(mask.data(), w_, h_));
        if (!fr) return error.set(std::string("segmentation failed: ") + silo::to_string(fr.status));
        t_.segment += thread_seconds() - t0;
        ++done_;
        return true;
    }

    /// The feedback hook (silo-track --feedback): the silhouette the tracker fitted to the frame the
    /// last next() gave (W x H, nonzero inside).  The next frame is segmented with it, grown by a few
    /// pixels, as its prior (segment_foreground's lower threshold there), in place of the self prior.
    void set_prior(silo::mask_view fitted) { segmenter_.set_external_prior(fitted); }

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
    const silo::person_selection_result& last_selection() const { return segmenter_.last_selection(); }
    const char* mode_name() const {
        return mode_ == background_mode::batch        ? "batch"
               : mode_ == background_mode::online     ? "online"
               : mode_ == background_mode::plate_file ? "plate"
                                                      : "plate-frames";
    }

private:
    // Feed frames (at most `limit`, all when < 0) to the batch estimator; when the number of frames
    // is known, frames between samples are skipped, not decoded.
    bool sample_frames(silo::io::frame_source& src, long long limit, long long expected, silo::batch_background& bb,
                       long long& read, const std::string& label, pipeline_error& error) {
        silo::io::frame f;
        read = 0;
        if (expected >= 0) bb.expect_frames(static_cast<long>(expected));
        const std::size_t total = expected > 0 ? static_cast<std::size_t>(expected) : 0;
        for (;;) {
            if (limit >= 0 && read >= limit) break;
            const double t0 = thread_seconds();
            if (!bb.wants_next()) {
                std::int64_t skipped = 0;
                const silo::io::parse_result r = src.skip(1, skipped);
                t_.decode += thread_seconds() - t0;
                if (!r) return error.set(r.description());
                if (skipped == 0) break;
                bb.pass();
                ++read;
                messages_.step(label, static_cast<std::size_t>(read), total);
                continue;
            }
            bool got = false;
            const silo::io::parse_result r = src.next(f, got);
            t_.decode += thread_seconds() - t0;
            if (!r) return error.set(r.description());
            if (!got) break;
            if (f.width != bb.width() || f.height != bb.height()) return error.set(frame_size_error(f, bb.width(), bb.height()));
            const double t1 = thread_seconds();
            bb.add(view_of(f));
            t_.model += thread_seconds() - t1;
            ++read;
            messages_.step(label, static_cast<std::size_t>(read), total);
        }
        messages_.done(label);
        return true;
    }

    bool estimate_background(pipeline_error& error) {
        std::unique_ptr<silo::io::frame_source> plate_src;
        silo::io::frame_source* from = src_.get();
        long long limit = -1;
        if (mode_ == background_mode::plate_file) {
            const silo::io::parse_result r = silo::io::open_frame_source(opt_.plate, plate_src, frame_source_options_for(opt_));
            if (!r) return error.set("background plate: " + r.description());
            if (plate_src->width() != w_ || plate_src->height() != h_)
                return error.set("background plate " + opt_.plate + " is " + std::to_string(plate_src->width()) + " x " +
                                       std::to_string(plate_src->height()) + " but " + input_ + " is " + std::to_string(w_) +
                                       " x " + std::to_string(h_));
            from = plate_src.get();
        } else {
            if (!skip_frames(*src_, opt_.start, error)) return false;
            limit = mode_ == background_mode::plate_frames ? opt_.plate_frames : opt_.frames;
        }
        // Unless --samples says otherwise, large frames keep fewer samples, to stay under 512 MB.
        int samples = opt_.samples;
        constexpr std::size_t budget = std::size_t{512} << 20;
        while (!opt_.samples_given && samples > 8 && silo::batch_background::required_bytes(w_, h_, samples) > budget) samples -= 2;
        const std::size_t bytes = silo::batch_background::required_bytes(w_, h_, samples);
        std::vector<std::byte> mem(bytes);
        silo::batch_background bb(mem, w_, h_, samples);
        messages_.say(std::string(mode_name()) + " background: keeping up to " + std::to_string(bb.capacity()) +
                      " sampled frames in memory (" + megabytes(bytes) + ")");
        long long expected = from->frame_count();
        if (expected >= 0 && from == src_.get()) expected = std::max(0LL, expected - opt_.start);
        if (limit >= 0 && (expected < 0 || expected > limit)) expected = limit;
        if (from->frame_count() < 0) expected = -1; // unknown length (video): decode every frame
        if (!sample_frames(*from, limit, expected, bb, batch_frames_, mode_ == background_mode::plate_file ? "plate" : "background",
                           error))
            return false;
        if (batch_frames_ == 0)
            return error.set((mode_ == background_mode::plate_file ? opt_.plate : input_) + ": no frames to build the background from");
        const double t0 = thread_seconds();
        std::vector<std::uint8_t> scratch(pixels());
        const silo::two_pass_result tp =
            silo::estimate_two_pass(bb, segmenter_.model(), opt_.batch, segmenter_.cut_options(), opt_.two_pass,
                                    segmenter_.workspace(), silo::mutable_mask_view(scratch.data(), w_, h_));
        const silo::batch_estimate_result& est = tp.estimate;
        t_.model += thread_seconds() - t0;
        if (!est) return error.set(std::string("background estimate failed: ") + silo::to_string(est.status));
        messages_.say("background from " + std::to_string(est.samples) + " of " + std::to_string(batch_frames_) + " frames; " +
                      std::to_string(est.ghosts) + " ghost blobs repaired (" + std::to_string(est.repaired_pixels) + " pixels)");
        if (mode_ != background_mode::plate_file) {
            const silo::io::parse_result r = src_->rewind();
            if (!r) return error.set(r.description());
        }
        return true;
    }

    stage_messages messages_;
    segmentation_options opt_;
    std::string input_, input_name_;
    std::unique_ptr<silo::io::frame_source> src_;
    int w_ = 0, h_ = 0;
    background_mode mode_ = background_mode::auto_;
    bool learn_online_ = false;
    long long batch_frames_ = 0, done_ = 0;
    segmentation_timings t_;
    std::vector<std::byte> segmenter_mem_;
    silo::frame_segmenter segmenter_;
};

} // namespace silo::pipeline
