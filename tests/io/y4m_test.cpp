// YUV4MPEG2: header parsing (valid forms, malformed ones at exact byte
// offsets), the stream reader over memory, and the colour conversion.
#include <doctest/doctest.h>

#include "silo/io/y4m.hpp"

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace {

silo::io::parse_result parse(const std::string& s, silo::io::y4m_header& h) {
    return silo::io::parse_y4m_header(s, h, "test.y4m");
}

struct bad_case {
    const char* text;
    silo::io::parse_status status;
    std::size_t offset;
};

// A FILE* over a copy of `bytes` (tmpfile, so it also works where fmemopen is missing).
std::FILE* stream_of(const std::string& bytes) {
    std::FILE* f = std::tmpfile();
    REQUIRE(f != nullptr);
    REQUIRE(std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size());
    std::rewind(f);
    return f;
}

} // namespace

TEST_CASE("io: y4m header fields") {
    silo::io::y4m_header h;
    REQUIRE(parse("YUV4MPEG2 W320 H240 F25:1 Ip A1:1 C444 XYSCSS=444\n", h));
    CHECK(h.width == 320);
    CHECK(h.height == 240);
    CHECK(h.fps_num == 25);
    CHECK(h.fps_den == 1);
    CHECK(h.interlace == 'p');
    CHECK(h.aspect_num == 1);
    CHECK(h.chroma == silo::io::y4m_chroma::c444);
    CHECK(h.frame_bytes() == 320u * 240u * 3u);
    CHECK(h.header_bytes == 50);
    CHECK_FALSE(h.full_range);

    REQUIRE(parse("YUV4MPEG2 W5 H3\n", h)); // no C: 4:2:0, chroma planes rounded up
    CHECK(h.chroma == silo::io::y4m_chroma::c420);
    CHECK(h.colorspace == "420jpeg");
    CHECK(h.frame_bytes() == 15u + 2u * 3u * 2u);
    REQUIRE(parse("YUV4MPEG2 H3 W5 C422 XCOLORRANGE=FULL Qunknown-tag\n", h));
    CHECK(h.chroma == silo::io::y4m_chroma::c422);
    CHECK(h.full_range);
    CHECK(h.frame_bytes() == 15u + 2u * 3u * 3u);
    REQUIRE(parse("YUV4MPEG2 W4 H2 Cmono\n", h));
    CHECK(h.frame_bytes() == 8u);
    REQUIRE(parse("YUV4MPEG2 W4 H2 C420mpeg2\nFRAME\n", h)); // only the first line is the header
    CHECK(h.header_bytes == 26);
}

TEST_CASE("io: y4m malformed headers fail at the exact byte offset") {
    const bad_case cases[] = {
        {"", silo::io::parse_status::unexpected_end, 0},
        {"YUV4", silo::io::parse_status::unexpected_end, 4},
        {"YUV4MPEG W4 H2\n", silo::io::parse_status::unexpected_token, 0},
        {"RIFF....AVI LIST", silo::io::parse_status::unexpected_token, 0},
        {"YUV4MPEG2W4 H2\n", silo::io::parse_status::unexpected_token, 9},
        {"YUV4MPEG2 W4 H2", silo::io::parse_status::unexpected_end, 15},
        {"YUV4MPEG2 W0 H2\n", silo::io::parse_status::invalid_value, 10},
        {"YUV4MPEG2 W-4 H2\n", silo::io::parse_status::invalid_value, 10},
        {"YUV4MPEG2 W4 Hx\n", silo::io::parse_status::bad_number, 13},
        {"YUV4MPEG2 W4 H2.5\n", silo::io::parse_status::bad_number, 13},
        {"YUV4MPEG2 W4\n", silo::io::parse_status::invalid_value, 12},
        {"YUV4MPEG2 H2 F25:1\n", silo::io::parse_status::invalid_value, 18},
        {"YUV4MPEG2 W4 H2 C420p10\n", silo::io::parse_status::invalid_value, 16},
        {"YUV4MPEG2 W4 H2 F25\n", silo::io::parse_status::bad_number, 16},
        {"YUV4MPEG2 W4 H2 F0:1\n", silo::io::parse_status::bad_number, 16},
        {"YUV4MPEG2 W4 H2 Aone\n", silo::io::parse_status::bad_number, 16},
        {"YUV4MPEG2 W4 H2 Iz\n", silo::io::parse_status::unexpected_token, 16},
        {"YUV4MPEG2 W99999 H2\n", silo::io::parse_status::limit_exceeded, 10},
        {"YUV4MPEG2 W4 H2 F30000:1001 Cfoo\n", silo::io::parse_status::invalid_value, 28},
    };
    for (const bad_case& c : cases) {
        silo::io::y4m_header h;
        const silo::io::parse_result r = parse(c.text, h);
        CAPTURE(c.text);
        CHECK(r.status == c.status);
        CHECK(r.byte_offset == c.offset);
        CHECK(r.description().find("test.y4m: y4m header at byte offset " + std::to_string(c.offset) + ": ") == 0);
    }
    // A header line longer than the limit.
    silo::io::y4m_header h;
    std::string longer = "YUV4MPEG2 W4 H2 X" + std::string(5000, 'a') + "\n";
    const silo::io::parse_result r = parse(longer, h);
    CHECK(r.status == silo::io::parse_status::limit_exceeded);
    CHECK(r.byte_offset == 4096);
    CHECK(r.message.find("longer than 4096 bytes") != std::string::npos);
}

TEST_CASE("io: y4m reader streams frames and stops cleanly") {
    // Two 4 x 2 C444 full-range frames: grey, then pure luma 255.
    std::string s = "YUV4MPEG2 W4 H2 F25:1 C444 XCOLORRANGE=FULL\n";
    s += "FRAME\n" + std::string(8, '\x80') + std::string(16, '\x80');
    s += "FRAME Ixyz\n" + std::string(8, '\xff') + std::string(16, '\x80');
    std::FILE* f = stream_of(s);
    silo::io::y4m_reader rd;
    REQUIRE(rd.open(f, "two.y4m"));
    CHECK(rd.header().width == 4);
    std::vector<std::uint8_t> rgb;
    bool got = false;
    REQUIRE(rd.next(rgb, got));
    REQUIRE(got);
    REQUIRE(rgb.size() == 24u);
    CHECK(rgb[0] == 128);
    CHECK(rgb[23] == 128);
    REQUIRE(rd.next(rgb, got));
    REQUIRE(got);
    CHECK(rgb[0] == 255);
    CHECK(rgb[1] == 255);
    REQUIRE(rd.next(rgb, got));
    CHECK_FALSE(got);
    CHECK(rd.frames_read() == 2u);
    CHECK(rd.offset() == s.size());
    std::fclose(f);
}

TEST_CASE("io: y4m reader reports broken frames at their byte offset") {
    const std::string header = "YUV4MPEG2 W4 H2 Cmono\n"; // 22 bytes, frames of 8 bytes
    SUBCASE("truncated picture data") {
        const std::string s = header + "FRAME\n" + std::string(8, 'a') + "FRAME\n" + std::string(5, 'b');
        std::FILE* f = stream_of(s);
        silo::io::y4m_reader rd;
        REQUIRE(rd.open(f, "cut.y4m"));
        std::vector<std::uint8_t> rgb;
        bool got = false;
        REQUIRE(rd.next(rgb, got));
        const silo::io::parse_result r = rd.next(rgb, got);
        CHECK(r.status == silo::io::parse_status::unexpected_end);
        CHECK_FALSE(got);
        CHECK(r.byte_offset == s.size());
        CHECK(r.description() == "cut.y4m: frame 2 at byte offset 36 is truncated: 5 of 8 bytes of picture data");
        std::fclose(f);
    }
    SUBCASE("a frame that does not start with FRAME") {
        const std::string s = header + "FRAME\n" + std::string(8, 'a') + "FRAMX\n" + std::string(8, 'b');
        std::FILE* f = stream_of(s);
        silo::io::y4m_reader rd;
        REQUIRE(rd.open(f, "bad.y4m"));
        std::vector<std::uint8_t> rgb;
        bool got = false;
        REQUIRE(rd.next(rgb, got));
        const silo::io::parse_result r = rd.next(rgb, got);
        CHECK(r.status == silo::io::parse_status::unexpected_token);
        CHECK(r.byte_offset == 36);
        CHECK(r.description() == "bad.y4m: frame 2 header at byte offset 36: expected 'FRAME', found 'FRAMX?' (after frame 1's 8 "
                                 "bytes of picture data: a frame of another size, or a corrupt stream)");
        std::fclose(f);
    }
    SUBCASE("a second stream header mid-stream: another frame size, or the same one") {
        for (const bool resized : {true, false}) {
            const std::string s = header + "FRAME\n" + std::string(8, 'a') +
                                  (resized ? "YUV4MPEG2 W8 H4 Cmono\n" : header) + "FRAME\n" + std::string(resized ? 32 : 8, 'b');
            std::FILE* f = stream_of(s);
            silo::io::y4m_reader rd;
            REQUIRE(rd.open(f, "two.y4m"));
            std::vector<std::uint8_t> rgb;
            bool got = false;
            REQUIRE(rd.next(rgb, got));
            const silo::io::parse_result r = rd.next(rgb, got);
            CHECK(r.status == silo::io::parse_status::unexpected_token);
            CHECK_FALSE(got);
            CHECK(r.byte_offset == 36);
            if (resized)
                CHECK(r.description() == "two.y4m: frame 2 header at byte offset 36: a new stream header 'YUV4MPEG2 W8 H4 Cmono' "
                                         "where a FRAME was expected: the frame size changes from 4x2 to 8x4 mid-stream, "
                                         "which one y4m stream cannot do");
            else
                CHECK(r.description() == "two.y4m: frame 2 header at byte offset 36: a new stream header 'YUV4MPEG2 W4 H2 Cmono' "
                                         "where a FRAME was expected (concatenated streams?): one y4m stream has one header; "
                                         "this one's frames are 4x2");
            std::fclose(f);
        }
    }
    SUBCASE("FRAME glued to the picture data") {
        const std::string s = header + "FRAMEabcdefgh";
        std::FILE* f = stream_of(s);
        silo::io::y4m_reader rd;
        REQUIRE(rd.open(f, "glued.y4m"));
        std::vector<std::uint8_t> rgb;
        bool got = false;
        const silo::io::parse_result r = rd.next(rgb, got);
        CHECK(r.status == silo::io::parse_status::unexpected_token);
        CHECK(r.byte_offset == 22);
        std::fclose(f);
    }
    SUBCASE("an empty stream and a stream that is not y4m") {
        std::FILE* f = stream_of("");
        silo::io::y4m_reader rd;
        const silo::io::parse_result r = rd.open(f, "empty.y4m");
        CHECK(r.status == silo::io::parse_status::unexpected_end);
        std::fclose(f);
        std::FILE* g = stream_of("\x89PNG\r\n\x1a\n....");
        const silo::io::parse_result r2 = rd.open(g, "image.y4m");
        CHECK(r2.status == silo::io::parse_status::unexpected_token);
        CHECK(r2.byte_offset == 0);
        std::fclose(g);
    }
}

TEST_CASE("io: y4m colour conversion (BT.601, limited and full range, 4:2:0 replication)") {
    silo::io::y4m_header h;
    REQUIRE(silo::io::parse_y4m_header("YUV4MPEG2 W2 H2 C420jpeg\n", h));
    // Limited range: Y 16 -> black, 235 -> white; one chroma sample for the 2 x 2 block.
    const std::uint8_t planes[6] = {16, 235, 235, 16, 128, 128};
    std::uint8_t rgb[12];
    silo::io::y4m_to_rgb(h, planes, rgb);
    CHECK(rgb[0] == 0);
    CHECK(rgb[3] == 255);
    CHECK(rgb[4] == 255);
    CHECK(rgb[9] == 0);
    // Pure red in full range: Y 76, Cb 85, Cr 255.
    REQUIRE(silo::io::parse_y4m_header("YUV4MPEG2 W1 H1 C444 XCOLORRANGE=FULL\n", h));
    const std::uint8_t red[3] = {76, 85, 255};
    silo::io::y4m_to_rgb(h, red, rgb);
    CHECK(rgb[0] >= 253);
    CHECK(rgb[1] <= 2);
    CHECK(rgb[2] <= 2);
}
