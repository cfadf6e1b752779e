// tools/common/segmentation_pipeline.hpp - the pipeline layer's segmentation
// (silo/pipeline/segmentation.hpp) with the tools' messages, for silo-segment and silo-track.
//
// WHY here and not in each tool: both tools take the same background options with the same
// meaning (segmentation_options.hpp reads them); the steps themselves are the library's.
#pragma once

#include "common/cli.hpp"
#include "common/segmentation_options.hpp"

#include "silo/pipeline/segmentation.hpp"

#include <cstddef>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace silo::cli {

using silo::pipeline::segmentation_timings;
using silo::pipeline::thread_seconds;
using silo::pipeline::view_of;
using silo::pipeline::megabytes;
using silo::pipeline::frame_size_error;

// The pipeline layer's segmentation (silo/pipeline/segmentation.hpp) with the tools' messages:
// errors printed as "tool: error: ...", notes and progress bars on stderr unless quiet.

/// The error's exit code (1), printed.
inline int fail(std::string_view tool, const silo::pipeline::pipeline_error& e) { return fail(tool, e.message, e.hint); }

/// Open INPUT with the frame-size checks (silo::pipeline::open_checked_frame_source).
/// @return 0 or the exit code of an error (already printed)
inline int open_checked_frame_source(std::string_view tool, const std::string& input, const segmentation_options& a,
                                     std::unique_ptr<silo::io::frame_source>& src) {
    silo::pipeline::pipeline_error e;
    return silo::pipeline::open_checked_frame_source(input, a, src, e) ? 0 : fail(tool, e);
}

/// Skip the first `start` frames of `src`.  @return 0 or an error's exit code
inline int skip_frames(std::string_view tool, silo::io::frame_source& src, long long start) {
    silo::pipeline::pipeline_error e;
    return silo::pipeline::skip_frames(src, start, e) ? 0 : fail(tool, e);
}

/// The pipeline layer's notes as "tool: ..." lines and its progress as a bar in `bar` (a terminal
/// only), or nothing when quiet.
inline silo::pipeline::stage_messages tool_messages(std::string_view tool, bool quiet, std::unique_ptr<progress>& bar) {
    silo::pipeline::stage_messages m;
    if (quiet) return m;
    m.note = [tool](const std::string& line) { std::fprintf(stderr, "%.*s: %s\n", int(tool.size()), tool.data(), line.c_str()); };
    m.progress = [&bar](const std::string& label, std::size_t done, std::size_t total) {
        if (done == std::size_t(-1)) {
            bar.reset();
            return;
        }
        if (!bar) bar = std::make_unique<progress>(label, total, false);
        bar->update(done);
    };
    return m;
}

/// INPUT -> background model -> one mask per next() call, for a tool.
class segmentation_pipeline : public silo::pipeline::segmentation_pipeline {
public:
    /// @return 0 or the exit code of an error (already printed)
    int open(std::string_view tool, const std::string& input, const segmentation_options& a, bool quiet) {
        tool_ = tool;
        silo::pipeline::pipeline_error e;
        const bool ok = silo::pipeline::segmentation_pipeline::open(input, a, tool_messages(tool, quiet, bar_), e);
        bar_.reset();
        return ok ? 0 : fail(tool, e);
    }
    /// @return 0 or the exit code of an error (already printed)
    int next(silo::io::frame& f, std::span<std::uint8_t> mask, bool& got, silo::foreground_result& fr) {
        silo::pipeline::pipeline_error e;
        return silo::pipeline::segmentation_pipeline::next(f, mask, got, fr, e) ? 0 : fail(tool_, e);
    }

private:
    std::string_view tool_;
    std::unique_ptr<progress> bar_;
};

} // namespace silo::cli
