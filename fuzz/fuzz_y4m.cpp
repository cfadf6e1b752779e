// fuzz_y4m - libFuzzer harness for the YUV4MPEG2 reader (silo/io/y4m.hpp).
//
// What: the input is parsed twice, as the tools meet it:
//   * parse_y4m_header on the bytes (the span parser), with the default
//     limits: a rejection must name the source and give a byte offset inside
//     the input; an accepted header must have sizes within the limits and a
//     header length inside the input;
//   * y4m_reader over the same bytes as a stream (fmemopen), every frame read
//     to the end of the stream or the first error; each frame's RGB buffer
//     must be W x H x 3 bytes, and no more frames can come out than the
//     stream holds bytes for.
// Round trip (there is no y4m writer in silo::io): the header is written
//   again in canonical form from the parsed fields (W H F A I C and
//   XCOLORRANGE) followed by the input's frame bytes; reading that must give
//   the same header fields, the same number of frames and the same RGB.
// Memory: the reader grows its frame buffer with the bytes it actually reads,
//   so a header declaring 16384 x 16384 in a short input costs little.
// Build: see fuzz_bvh.cpp.  Seeds: fuzz/corpus/y4m/ (README there).
#include "fuzz_common.hpp"

#include "silo/io/y4m.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace {

using silo::fuzz::fail;

struct stream_result {
    bool opened = false;
    silo::io::y4m_header header;
    std::size_t frames = 0;
    std::size_t frames_end = 0; ///< bytes consumed up to the end of the last good frame
    std::vector<std::vector<std::uint8_t>> rgb;
};

// Read every frame of `bytes` through y4m_reader (keeping the RGB of the first few).
stream_result read_stream(const std::string& bytes, const char* name) {
    stream_result out;
    if (bytes.empty()) return out; // fmemopen of 0 bytes is not portable
    std::FILE* f = ::fmemopen(const_cast<char*>(bytes.data()), bytes.size(), "rb");
    if (!f) fail("fmemopen");
    silo::io::y4m_reader reader;
    const silo::io::parse_result r = reader.open(f, name);
    if (!r) {
        if (r.source != name || r.message.empty()) fail("open error without source or message");
        std::fclose(f);
        return out;
    }
    out.opened = true;
    out.header = reader.header();
    const std::size_t per_frame = out.header.frame_bytes();
    std::vector<std::uint8_t> rgb;
    for (;;) {
        bool got = false;
        const silo::io::parse_result fr = (out.frames % 2 == 0) ? reader.next(rgb, got) : reader.skip(got);
        if (!fr) {
            if (fr.source != name || fr.message.empty()) fail("frame error without source or message");
            if (fr.byte_offset > bytes.size()) fail("frame error offset past the end", fr.byte_offset);
            break;
        }
        if (!got) break;
        ++out.frames;
        out.frames_end = reader.offset();
        if (out.frames_end > bytes.size()) fail("reader consumed more bytes than the stream has");
        if ((out.frames - 1) % 2 == 0) {
            if (rgb.size() != std::size_t(out.header.width) * std::size_t(out.header.height) * 3)
                fail("RGB frame size", rgb.size());
            if (out.rgb.size() < 4) out.rgb.push_back(rgb);
        }
        if (out.frames * (per_frame + 6) > bytes.size()) fail("more frames than the stream holds bytes for");
    }
    std::fclose(f);
    return out;
}

std::string canonical_header(const silo::io::y4m_header& h) {
    std::string s = "YUV4MPEG2 W" + std::to_string(h.width) + " H" + std::to_string(h.height);
    if (h.fps_num || h.fps_den) s += " F" + std::to_string(h.fps_num) + ":" + std::to_string(h.fps_den);
    if (h.aspect_num || h.aspect_den) s += " A" + std::to_string(h.aspect_num) + ":" + std::to_string(h.aspect_den);
    s += " I";
    s += h.interlace;
    s += " C" + h.colorspace;
    if (h.full_range) s += " XCOLORRANGE=FULL";
    s += '\n';
    return s;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    const silo::io::y4m_limits limits;

    silo::io::y4m_header h;
    const silo::io::parse_result hr = silo::io::parse_y4m_header(bytes, h, "<fuzz>", limits);
    if (!hr) {
        if (hr.source != "<fuzz>" || hr.message.empty()) fail("header error without source or message");
        if (hr.byte_offset > std::max(size, limits.max_header_line)) fail("header error offset", hr.byte_offset);
    } else {
        if (h.width < 1 || h.height < 1 || h.width > limits.max_dimension || h.height > limits.max_dimension)
            fail("accepted header size out of limits");
        if (h.header_bytes == 0 || h.header_bytes > size || bytes[h.header_bytes - 1] != '\n')
            fail("header length", h.header_bytes);
    }

    const stream_result a = read_stream(bytes, "<stream>");
    // The stream reader reads at most max_header_line bytes of header: for a line within that,
    // it must agree with the span parser.
    if (hr && !a.opened) fail("span parser accepts a header the stream reader rejects");
    if (!a.opened) return 0;
    if (a.header.width != h.width || a.header.height != h.height || a.header.chroma != h.chroma)
        fail("stream reader and span parser disagree on the header");

    const std::string again = canonical_header(a.header) + bytes.substr(a.header.header_bytes);
    const stream_result b = read_stream(again, "<canonical>");
    if (!b.opened) fail("canonical header rejected");
    const silo::io::y4m_header& x = a.header;
    const silo::io::y4m_header& y = b.header;
    if (x.width != y.width || x.height != y.height || x.fps_num != y.fps_num || x.fps_den != y.fps_den ||
        x.aspect_num != y.aspect_num || x.aspect_den != y.aspect_den || x.interlace != y.interlace ||
        x.chroma != y.chroma || x.colorspace != y.colorspace || x.full_range != y.full_range)
        fail("canonical header: fields differ");
    if (a.frames != b.frames) fail("canonical header: frame count differs", b.frames);
    if (a.rgb != b.rgb) fail("canonical header: RGB differs");
    return 0;
}
