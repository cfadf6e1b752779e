// silo/io/frame_source.hpp - video frames, one at a time, from whatever the user has.
//
// open_frame_source(INPUT) accepts:
//   * a folder of images (PNG, JPEG, BMP, PNM, TGA): its image files in
//     frame-number order (the last run of digits in each name, "in000123.jpg"
//     -> 123; names without digits sort by name);
//   * a glob pattern of images ("frames/*.png"; quote it for the shell);
//   * one image file (a one-frame clip);
//   * a YUV4MPEG2 file (.y4m), read natively; "-" reads y4m from stdin;
//   * any other file is a video decoded by piping it through ffmpeg (as y4m,
//     4:4:4).  When ffmpeg is not installed the error says so and how to get it.
// Frames stream: only the current frame is in memory (plus the decoder's own
// buffers); next() reuses the caller's frame buffer.  Every frame carries its
// number: from the file name for images (when every name has a distinct
// number), else its 1-based position, as ffmpeg numbers extracted frames.
// rewind() starts again from the first frame (a second ffmpeg run for video;
// not possible for stdin), which is what a two-pass batch background needs.
// Errors are parse_results naming the file and what was wrong.
#pragma once

#include "silo/io/image_io.hpp"
#include "silo/io/parse_result.hpp"
#include "silo/io/y4m.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace silo::io {

struct frame {
    int width = 0;
    int height = 0;
    std::int64_t number = 0;        ///< frame number for output names (see above)
    std::int64_t index = 0;         ///< 0-based position in the source
    std::string name;               ///< the image file it came from (empty for video)
    std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes, interleaved RGB, rows top to bottom
};

enum class frame_source_kind : std::uint8_t { images, y4m, video };

struct frame_source_options {
    std::string ffmpeg = "ffmpeg";  ///< the ffmpeg executable (a name searched on PATH, or a path)
    image_read_options image{};
    y4m_limits y4m{};
};

class frame_source {
public:
    virtual ~frame_source() = default;

    /// Next frame into `f`; `got` is false at the end of the clip.
    virtual parse_result next(frame& f, bool& got) = 0;
    /// Skip up to `count` frames (cheaply where the format allows); `skipped` says how many.
    virtual parse_result skip(std::int64_t count, std::int64_t& skipped);
    /// Start again from the first frame.
    virtual parse_result rewind() = 0;
    virtual bool can_rewind() const noexcept = 0;

    frame_source_kind kind() const noexcept { return kind_; }
    /// "42 images in frames/", "video clip.avi (via ffmpeg)", ...
    const std::string& description() const noexcept { return description_; }
    int width() const noexcept { return width_; }
    int height() const noexcept { return height_; }
    /// Frames in the clip when known before reading it (image lists, y4m files); -1 otherwise.
    std::int64_t frame_count() const noexcept { return frame_count_; }
    /// Frames per second when the container says (0 when unknown, e.g. image folders).
    double fps() const noexcept { return fps_; }

protected:
    frame_source_kind kind_ = frame_source_kind::images;
    std::string description_;
    int width_ = 0, height_ = 0;
    std::int64_t frame_count_ = -1;
    double fps_ = 0;
};

/// Open INPUT as described at the top of this header.
parse_result open_frame_source(const std::string& input, std::unique_ptr<frame_source>& out,
                               const frame_source_options& options = {});

/// True when `exe` (a name on PATH or a path) is an executable file.
bool find_executable(const std::string& exe, std::string* resolved = nullptr);

/// The sentence used when ffmpeg is missing: what to install, and the alternatives.
std::string ffmpeg_install_hint();

/// Sorted image files of a folder or glob, with their frame numbers (as open_frame_source numbers them).
struct image_list_entry {
    std::string path;
    std::int64_t number = 0;
};
parse_result list_image_files(const std::string& folder_or_glob, std::vector<image_list_entry>& out);

} // namespace silo::io
