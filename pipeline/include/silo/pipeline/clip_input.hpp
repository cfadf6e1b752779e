// silo/pipeline/clip_input.hpp - a clip's masks from any input: a folder of masks read as they
// are, a folder of frames or a video (a file, '-' for y4m on stdin) segmented
// (segmentation.hpp).
//
//   silo::pipeline::clip_input in;
//   in.open("walk.avi", {}, {}, error);        // or a folder of frames, or of masks
//   while (in.next(mask, got, error) && got) ...  // mask: width x height bytes, 0 or 255
//
// What kind an input is: a file or '-' is video; a folder (or glob) whose first image is strictly
// 0/255 grey is masks, otherwise frames.  Allocates once, at open (the pipeline layer).
#pragma once

#include "silo/pipeline/segmentation.hpp"
#include "silo/pipeline/stage_messages.hpp"

#include "silo/io/frame_source.hpp"
#include "silo/io/image_io.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

namespace silo::pipeline {

enum class input_kind { masks, frames, video };
inline const char* to_string(input_kind k) {
    return k == input_kind::masks ? "masks" : k == input_kind::frames ? "frames" : "video";
}

/// Every pixel 0 or 255 and grey: a mask, not a photograph.
inline bool strictly_binary(const silo::io::image8& img) {
    const int c = img.channels;
    for (std::size_t i = 0; i + std::size_t(c) <= img.pixels.size(); i += std::size_t(c)) {
        const std::uint8_t v = img.pixels[i];
        if (v != 0 && v != 255) return false;
        for (int k = 1; k < std::min(c, 3); ++k)
            if (img.pixels[i + std::size_t(k)] != v) return false;
    }
    return true;
}

/// Folders and globs are looked at; files and '-' are video.  `forced`: the kind to take.
inline input_kind classify_input(const std::string& input, std::optional<input_kind> forced = {}) {
    if (forced == input_kind::masks) return input_kind::masks;
    std::error_code ec;
    const bool folder = std::filesystem::is_directory(input, ec) || input.find_first_of("*?[") != std::string::npos;
    if (!folder || input == "-") return input_kind::video;
    if (forced) return input_kind::frames;
    std::vector<silo::io::image_list_entry> list;
    if (!silo::io::list_image_files(input, list) || list.empty()) return input_kind::masks; // opening says what is wrong
    silo::io::image8 img;
    silo::io::image_read_options ro;
    ro.max_pixels = max_frame_pixels;
    if (!silo::io::read_image(list.front().path, img, ro)) return input_kind::masks;
    return strictly_binary(img) ? input_kind::masks : input_kind::frames;
}

struct input_options {
    segmentation_options segmentation{}; ///< the background options; also --start and --frames for masks
    std::optional<input_kind> kind;      ///< unset: decided by classify_input (masks or frames)
};

class clip_input {
public:
    bool open(const std::string& input, const input_options& o, const stage_messages& messages, pipeline_error& error) {
        o_ = o;
        name_ = input == "-" ? std::string("<stdin>") : input;
        kind_ = classify_input(input, o.kind);
        if (kind_ == input_kind::masks) {
            if (!open_checked_frame_source(input, o.segmentation, masks_, error)) return false;
            if (!skip_frames(*masks_, o.segmentation.start, error)) return false;
            src_ = masks_.get();
        } else {
            if (!seg_.open(input, o.segmentation, messages, error)) return false;
            src_ = &seg_.source();
        }
        done_ = 0;
        return true;
    }

    /// The next mask (width x height bytes, 0 or 255); `got` false at the end.
    bool next(std::vector<std::uint8_t>& mask, bool& got, pipeline_error& error) {
        got = false;
        mask.resize(std::size_t(width()) * std::size_t(height()));
        if (kind_ != input_kind::masks) {
            silo::foreground_result fres;
            return seg_.next(frame_, mask, got, fres, error);
        }
        if (o_.segmentation.frames > 0 && done_ >= o_.segmentation.frames) return true;
        if (const auto r = src_->next(frame_, got); !r) return error.set(r.description());
        if (!got) return true;
        if (frame_.width != width() || frame_.height != height())
            return error.set((frame_.name.empty() ? name_ : frame_.name) + ": " + std::to_string(frame_.width) + "x" +
                             std::to_string(frame_.height) + " differs from the first mask's " + std::to_string(width()) +
                             "x" + std::to_string(height()));
        for (std::size_t i = 0; i < mask.size(); ++i) {
            const std::uint8_t* p = &frame_.rgb[3 * i];
            mask[i] = (77 * p[0] + 150 * p[1] + 29 * p[2]) >> 8 > 127 ? 255 : 0;
        }
        ++done_;
        return true;
    }

    /// Frames still to come when that is known or can be counted (a video read twice), else -1.
    bool frames_to_come(std::int64_t& known, pipeline_error& error) {
        const segmentation_options& so = o_.segmentation;
        known = kind_ == input_kind::masks ? src_->frame_count() : seg_.expected_frames();
        if (kind_ == input_kind::masks && known >= 0) {
            known = std::max<std::int64_t>(0, known - so.start);
            if (so.frames > 0) known = std::min<std::int64_t>(known, so.frames);
        }
        if (known < 0 && src_->can_rewind()) { // a video of unknown length: count it (from after --start)
            std::int64_t count = 0;
            if (const auto r = src_->skip(std::int64_t{1} << 40, count); !r) return error.set(r.description());
            if (const auto r = src_->rewind(); !r) return error.set(r.description());
            if (!skip_frames(*src_, so.start, error)) return false;
            known = count;
            if (so.frames > 0) known = std::min<std::int64_t>(known, so.frames);
        }
        return true;
    }

    int width() const { return src_->width(); }
    int height() const { return src_->height(); }
    /// The source's frame rate, 0 when it has none (image folders).
    double fps() const { return src_->fps(); }
    input_kind kind() const { return kind_; }
    const std::string& name() const { return name_; }
    /// The frame the last next() read (number, file name, pixels).
    silo::io::frame& frame() { return frame_; }
    silo::io::frame_source& source() { return *src_; }
    /// The segmentation (frames and video only).
    segmentation_pipeline& segmentation() { return seg_; }
    const segmentation_pipeline& segmentation() const { return seg_; }

private:
    input_options o_;
    std::string name_;
    input_kind kind_ = input_kind::masks;
    std::unique_ptr<silo::io::frame_source> masks_;
    segmentation_pipeline seg_;
    silo::io::frame_source* src_ = nullptr;
    silo::io::frame frame_;
    long long done_ = 0;
};

} // namespace silo::pipeline
