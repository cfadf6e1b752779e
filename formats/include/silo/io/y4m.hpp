// silo/io/y4m.hpp - YUV4MPEG2 (.y4m) video, read natively.
//
// Format: one text header line "YUV4MPEG2 W<width> H<height> F<num>:<den>
// I<p|t|b|m|?> A<num>:<den> C<colourspace> X<extension>...\n" (W and H
// required, the rest optional, unknown X... tags ignored), then per frame a
// line "FRAME[ params]\n" followed by the raw planes: Y (W*H bytes), then Cb
// and Cr at the chroma subsampling of the colour space.  Supported: 8-bit
// C420jpeg, C420paldv, C420mpeg2, C420 (the default when C is absent), C422,
// C444 and Cmono.  Conversion to RGB is BT.601, limited range unless the
// header says XCOLORRANGE=FULL; 4:2:0 / 4:2:2 chroma is replicated
// (nearest-neighbour).
// Errors name the byte offset in the stream, e.g.
//   "clip.y4m: y4m header at byte offset 14: width 'W0' must be 1..16384".
// The header parser works on a span (for tests and fuzzing); y4m_reader reads
// a stream (a file or a pipe) one frame at a time, so nothing but one frame
// is ever in memory.
#pragma once

#include "silo/io/parse_result.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace silo::io {

enum class y4m_chroma : std::uint8_t { c420, c422, c444, mono };

struct y4m_header {
    int width = 0;
    int height = 0;
    int fps_num = 0, fps_den = 0;     ///< 0:0 when absent
    int aspect_num = 0, aspect_den = 0;
    char interlace = '?';             ///< p, t, b, m or ? (absent)
    y4m_chroma chroma = y4m_chroma::c420;
    std::string colorspace = "420jpeg"; ///< the C tag as written (the default when absent)
    bool full_range = false;          ///< XCOLORRANGE=FULL
    std::size_t header_bytes = 0;     ///< length of the header line including its '\n'

    /// Bytes of one frame's planes.
    std::size_t frame_bytes() const noexcept;
};

struct y4m_limits {
    int max_dimension = 16384;
    std::size_t max_header_line = 4096; ///< bytes, including the '\n'
};

/// Parse the stream header at the start of `data` (which must contain the whole line and its '\n').
/// Errors: unexpected_end (no '\n' in the data), unexpected_token (bad magic / tag),
/// bad_number, limit_exceeded, invalid_value (unsupported colour space).  byte_offset is exact.
parse_result parse_y4m_header(std::string_view data, y4m_header& out, std::string_view source = {},
                              const y4m_limits& limits = {});

/// Convert one frame's planes (frame_bytes() bytes) to interleaved RGB (W*H*3 bytes).
void y4m_to_rgb(const y4m_header& h, const std::uint8_t* planes, std::uint8_t* rgb);

/// Streams frames from a FILE* (a file or a pipe); the caller owns the FILE*.
class y4m_reader {
public:
    /// Read and parse the stream header.  `source` names the stream in errors.
    parse_result open(std::FILE* f, std::string source, const y4m_limits& limits = {});

    /// Read the next frame into `rgb` (resized to W*H*3 once).  `got` is false at a clean end of stream.
    /// Errors: unexpected_token (no "FRAME"; a second "YUV4MPEG2" header mid-stream is named as
    /// such, with the frame size it would change to), unexpected_end (truncated frame), limit_exceeded.
    /// Each names the 1-based frame and the byte offset where it starts.
    parse_result next(std::vector<std::uint8_t>& rgb, bool& got);

    /// Skip the next frame without converting it.
    parse_result skip(bool& got);

    const y4m_header& header() const noexcept { return header_; }
    std::size_t offset() const noexcept { return offset_; }  ///< bytes consumed so far
    std::size_t frames_read() const noexcept { return frames_; }

private:
    parse_result read_frame(bool& got);
    parse_result error(parse_status s, std::size_t at, std::string message) const;

    std::FILE* f_ = nullptr;
    std::string source_;
    y4m_limits limits_;
    y4m_header header_;
    std::size_t offset_ = 0;
    std::size_t frames_ = 0;
    std::vector<std::uint8_t> planes_;
};

} // namespace silo::io
