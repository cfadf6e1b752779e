// Frame sources: image folders and globs (numbered from the names), single
// images, y4m files, ffmpeg-decoded video, and their errors.
#include "support.hpp"

#include "silo/io/frame_source.hpp"
#include "silo/io/image_io.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const char* name) {
    const fs::path d = fs::temp_directory_path() / (std::string("silo-test-") + name + "-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// A W x H RGB PNG whose every pixel is (v, v / 2, 255 - v).
void write_png(const fs::path& p, int w, int h, std::uint8_t v) {
    std::vector<std::uint8_t> px(static_cast<std::size_t>(w * h * 3));
    for (std::size_t i = 0; i < px.size(); i += 3) {
        px[i] = v;
        px[i + 1] = static_cast<std::uint8_t>(v / 2);
        px[i + 2] = static_cast<std::uint8_t>(255 - v);
    }
    std::string png;
    REQUIRE(silo::io::encode_png(px.data(), w, h, 3, w * 3, png));
    std::FILE* f = std::fopen(p.string().c_str(), "wb");
    REQUIRE(f);
    std::fwrite(png.data(), 1, png.size(), f);
    std::fclose(f);
}

// A grey C444 full-range y4m of `frames` frames, frame k having luma 10 * k.
std::string y4m_bytes(int w, int h, int frames) {
    std::string s = "YUV4MPEG2 W" + std::to_string(w) + " H" + std::to_string(h) + " F25:1 C444 XCOLORRANGE=FULL\n";
    for (int k = 0; k < frames; ++k) {
        s += "FRAME\n";
        s += std::string(static_cast<std::size_t>(w * h), static_cast<char>(10 * k));
        s += std::string(static_cast<std::size_t>(2 * w * h), '\x80');
    }
    return s;
}

void write_file(const fs::path& p, const std::string& bytes) {
    std::FILE* f = std::fopen(p.string().c_str(), "wb");
    REQUIRE(f);
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
}

std::vector<silo::io::frame> read_all(silo::io::frame_source& src) {
    std::vector<silo::io::frame> out;
    for (;;) {
        silo::io::frame f;
        bool got = false;
        const silo::io::parse_result r = src.next(f, got);
        REQUIRE_MESSAGE(r.ok(), r.description());
        if (!got) break;
        out.push_back(std::move(f));
    }
    return out;
}

} // namespace

TEST_CASE("io: image folder frames come in frame-number order with their numbers") {
    const fs::path d = temp_dir("frames");
    write_png(d / "in000010.png", 6, 4, 100);
    write_png(d / "in000002.png", 6, 4, 20);
    write_png(d / "in000100.png", 6, 4, 200);
    write_file(d / "notes.txt", "not an image");
    std::unique_ptr<silo::io::frame_source> src;
    const silo::io::parse_result r = silo::io::open_frame_source(d.string(), src);
    REQUIRE_MESSAGE(r.ok(), r.description());
    CHECK(src->kind() == silo::io::frame_source_kind::images);
    CHECK(src->width() == 6);
    CHECK(src->height() == 4);
    CHECK(src->frame_count() == 3);
    CHECK(src->can_rewind());
    const auto frames = read_all(*src);
    REQUIRE(frames.size() == 3u);
    CHECK(frames[0].number == 2);
    CHECK(frames[1].number == 10);
    CHECK(frames[2].number == 100);
    CHECK(frames[0].rgb[0] == 20);
    CHECK(frames[2].rgb[2] == 55);
    CHECK(frames[1].index == 1);
    // Rewind and skip.
    REQUIRE(src->rewind());
    std::int64_t skipped = 0;
    REQUIRE(src->skip(2, skipped));
    CHECK(skipped == 2);
    const auto rest = read_all(*src);
    REQUIRE(rest.size() == 1u);
    CHECK(rest[0].number == 100);
    // A glob picks a subset.
    const silo::io::parse_result g = silo::io::open_frame_source((d / "in00001*.png").string(), src);
    REQUIRE_MESSAGE(g.ok(), g.description());
    CHECK(src->frame_count() == 1);
    CHECK(read_all(*src).at(0).number == 10);
    fs::remove_all(d);
}

TEST_CASE("io: image frames without distinct numbers are numbered by position") {
    const fs::path d = temp_dir("names");
    write_png(d / "b.png", 3, 3, 1);
    write_png(d / "a.png", 3, 3, 2);
    write_png(d / "c7.png", 3, 3, 3);
    std::unique_ptr<silo::io::frame_source> src;
    REQUIRE(silo::io::open_frame_source(d.string(), src));
    const auto frames = read_all(*src);
    REQUIRE(frames.size() == 3u);
    CHECK(fs::path(frames[0].name).filename() == "a.png");
    CHECK(frames[0].number == 1);
    CHECK(frames[2].number == 3);
    // One image is a one-frame clip, numbered from its name.
    write_png(d / "shot_0042.png", 3, 3, 9);
    REQUIRE(silo::io::open_frame_source((d / "shot_0042.png").string(), src));
    const auto one = read_all(*src);
    REQUIRE(one.size() == 1u);
    CHECK(one[0].number == 42);
    fs::remove_all(d);
}

TEST_CASE("io: image folder errors name the file and the problem") {
    const fs::path d = temp_dir("badframes");
    std::unique_ptr<silo::io::frame_source> src;
    silo::io::parse_result r = silo::io::open_frame_source(d.string(), src);
    CHECK_FALSE(r.ok());
    CHECK(r.description().find("has no image files") != std::string::npos);
    write_png(d / "f1.png", 6, 4, 1);
    write_png(d / "f2.png", 5, 4, 1);
    write_file(d / "f3.png", "garbage");
    REQUIRE(silo::io::open_frame_source(d.string(), src));
    silo::io::frame f;
    bool got = false;
    REQUIRE(src->next(f, got));
    r = src->next(f, got);
    CHECK_FALSE(r.ok());
    CHECK(r.description().find("f2.png: frame is 5 x 4 but the first frame") != std::string::npos);
    r = src->next(f, got);
    CHECK_FALSE(r.ok());
    CHECK(r.description().find("f3.png") != std::string::npos);
    r = silo::io::open_frame_source((d / "missing.avi").string(), src);
    CHECK(r.description().find("no such file or folder") != std::string::npos);
    r = silo::io::open_frame_source((d / "nothing*.png").string(), src);
    CHECK(r.description().find("no files match") != std::string::npos);
    fs::remove_all(d);
}

TEST_CASE("io: y4m files stream natively, with frame numbers from 1") {
    const fs::path d = temp_dir("y4m");
    write_file(d / "clip.y4m", y4m_bytes(8, 6, 5));
    std::unique_ptr<silo::io::frame_source> src;
    REQUIRE(silo::io::open_frame_source((d / "clip.y4m").string(), src));
    CHECK(src->kind() == silo::io::frame_source_kind::y4m);
    CHECK(src->fps() == doctest::Approx(25.0));
    CHECK(src->frame_count() == 5);
    std::int64_t skipped = 0;
    REQUIRE(src->skip(1, skipped));
    const auto frames = read_all(*src);
    REQUIRE(frames.size() == 4u);
    CHECK(frames[0].number == 2);
    CHECK(frames[0].rgb[0] == 10);
    CHECK(frames[3].rgb[0] == 40);
    REQUIRE(src->rewind());
    CHECK(read_all(*src).size() == 5u);
    // A truncated file reports where.
    std::string cut = y4m_bytes(8, 6, 2);
    cut.resize(cut.size() - 10);
    write_file(d / "cut.y4m", cut);
    REQUIRE(silo::io::open_frame_source((d / "cut.y4m").string(), src));
    silo::io::frame f;
    bool got = false;
    REQUIRE(src->next(f, got));
    const silo::io::parse_result r = src->next(f, got);
    CHECK(r.status == silo::io::parse_status::unexpected_end);
    CHECK(r.description().find("cut.y4m: frame 2 at byte offset") != std::string::npos);
    fs::remove_all(d);
}

TEST_CASE("io: video without ffmpeg says how to get it") {
    const fs::path d = temp_dir("noffmpeg");
    write_file(d / "clip.avi", "RIFF....AVI ");
    silo::io::frame_source_options o;
    o.ffmpeg = (d / "no-such-ffmpeg").string();
    std::unique_ptr<silo::io::frame_source> src;
    const silo::io::parse_result r = silo::io::open_frame_source((d / "clip.avi").string(), src, o);
    CHECK_FALSE(r.ok());
    CHECK(r.description().find("needs ffmpeg, which was not found") != std::string::npos);
    CHECK(r.description().find("apt-get install ffmpeg") != std::string::npos);
    fs::remove_all(d);
}

TEST_CASE("io: video files are decoded through ffmpeg") {
    if (!silo::io::find_executable("ffmpeg")) {
        MESSAGE("ffmpeg not installed: skipping the video decoding case");
        return;
    }
    const fs::path d = temp_dir("ffmpeg");
    write_file(d / "clip.y4m", y4m_bytes(16, 8, 6));
    const std::string cmd = "ffmpeg -hide_banner -loglevel error -nostdin -y -i '" + (d / "clip.y4m").string() +
                            "' -c:v ffv1 '" + (d / "clip.mkv").string() + "'";
    REQUIRE(std::system(cmd.c_str()) == 0);
    std::unique_ptr<silo::io::frame_source> src;
    const silo::io::parse_result r = silo::io::open_frame_source((d / "clip.mkv").string(), src);
    REQUIRE_MESSAGE(r.ok(), r.description());
    CHECK(src->kind() == silo::io::frame_source_kind::video);
    CHECK(src->width() == 16);
    CHECK(src->height() == 8);
    const auto frames = read_all(*src);
    REQUIRE(frames.size() == 6u);
    CHECK(frames[5].number == 6);
    CHECK(std::abs(int(frames[3].rgb[0]) - 30) <= 2); // lossless codec, colour conversions round
    REQUIRE(src->rewind());
    CHECK(read_all(*src).size() == 6u);
    // Something ffmpeg cannot read: its own message comes through.
    write_file(d / "junk.avi", "this is not a video");
    const silo::io::parse_result bad = silo::io::open_frame_source((d / "junk.avi").string(), src);
    CHECK_FALSE(bad.ok());
    MESSAGE(bad.description());
    CHECK(bad.description().find("junk.avi: ffmpeg could not decode this file") != std::string::npos);
    fs::remove_all(d);
}

TEST_CASE("io: a PNG with empty IDAT chunks decodes to the same pixels (stb would copy into a null buffer)") {
    // fuzz_image found that stb_image copies a zero-length first IDAT into its still null buffer
    // (undefined behaviour; the sanitizer builds replay that input from fuzz/corpus/image).  Empty
    // IDAT chunks carry nothing: decode_image drops them, so the pixels are the file's.
    const int w = 4, h = 3;
    std::vector<std::uint8_t> grey(static_cast<std::size_t>(w * h));
    for (std::size_t i = 0; i < grey.size(); ++i) grey[i] = static_cast<std::uint8_t>(200 - i * 13);
    std::string png;
    REQUIRE(silo::io::encode_png(grey.data(), w, h, 1, w, png));
    // An empty IDAT (length 0, "IDAT", its CRC 0x35af061e) right after IHDR (8 + 25 bytes) and one
    // before IEND (the last 12 bytes).
    const std::string empty("\0\0\0\0IDAT\x35\xaf\x06\x1e", 12);
    std::string odd = png;
    odd.insert(odd.size() - 12, empty);
    odd.insert(33, empty);
    REQUIRE(odd.compare(37, 4, "IDAT") == 0);
    silo::io::image8 img;
    silo::io::image_read_options o;
    o.channels = 1;
    const silo::io::parse_result r =
        silo::io::decode_image(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(odd.data()), odd.size()), "odd.png", img, o);
    REQUIRE_MESSAGE(r, r.description());
    CHECK(img.width == w);
    CHECK(img.height == h);
    CHECK(img.pixels == grey);

    // The file may end inside the empty IDAT's CRC: stb has copied its (no) data by then.  That
    // chunk is dropped too; what is left is a cut file, refused with a message.
    const std::string cut = png.substr(0, 33) + std::string("\0\0\0\0IDAT\x35\xaf", 10);
    const silo::io::parse_result c =
        silo::io::decode_image(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(cut.data()), cut.size()), "cut.png", img, o);
    CHECK_FALSE(c);
    CHECK(c.description().find("cut.png") != std::string::npos);
}

TEST_CASE("io: PNG round trip through encode_png and read_image") {
    const int w = 5, h = 3;
    std::vector<std::uint8_t> grey(static_cast<std::size_t>(w * h));
    for (std::size_t i = 0; i < grey.size(); ++i) grey[i] = static_cast<std::uint8_t>(i * 17);
    std::string png;
    REQUIRE(silo::io::encode_png(grey.data(), w, h, 1, w, png));
    silo::io::image8 img;
    silo::io::image_read_options o;
    o.channels = 1;
    REQUIRE(silo::io::decode_image(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(png.data()), png.size()),
                                   "mem.png", img, o));
    CHECK(img.width == w);
    CHECK(img.pixels == grey);
    o.max_pixels = 10;
    const silo::io::parse_result big = silo::io::decode_image(
        std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(png.data()), png.size()), "mem.png", img, o);
    CHECK(big.status == silo::io::parse_status::limit_exceeded);
    std::string none;
    CHECK_FALSE(silo::io::encode_png(grey.data(), w, h, 1, w - 1, none)); // stride shorter than a row
    CHECK(silo::io::is_image_file_name("A/B.JPG"));
    CHECK_FALSE(silo::io::is_image_file_name("a.png/clip"));
}
