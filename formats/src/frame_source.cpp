// Frame sources: image folders / globs / single images, y4m files and stdin,
// and videos piped through ffmpeg as y4m.
#include "silo/io/frame_source.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <glob.h>
#include <sys/stat.h>
#include <unistd.h>

namespace silo::io {

namespace fs = std::filesystem;

namespace {

parse_result fail(const std::string& source, parse_status s, std::string message) {
    parse_result r;
    r.status = s;
    r.source = source;
    r.message = std::move(message);
    return r;
}

parse_result ok_result(const std::string& source) {
    parse_result r;
    r.source = source;
    return r;
}

// The last run of digits in the file name without its extension; -1 when there is none.
std::int64_t number_in_name(const std::string& path) {
    const std::string stem = fs::path(path).stem().string();
    std::size_t end = stem.size();
    while (end > 0 && !(stem[end - 1] >= '0' && stem[end - 1] <= '9')) --end;
    if (end == 0) return -1;
    std::size_t begin = end;
    while (begin > 0 && stem[begin - 1] >= '0' && stem[begin - 1] <= '9') --begin;
    if (end - begin > 15) begin = end - 15;
    return std::strtoll(stem.substr(begin, end - begin).c_str(), nullptr, 10);
}

std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) {
        if (c == '\'')
            out += "'\\''";
        else
            out += c;
    }
    out += "'";
    return out;
}

bool has_glob_chars(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

std::string lower_ext(const std::string& path) {
    std::string e = fs::path(path).extension().string();
    for (char& c : e) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    return e;
}

// --- image files --------------------------------------------------------------------------

class image_source final : public frame_source {
public:
    image_source(std::vector<image_list_entry> files, std::string description, const image_read_options& o)
        : files_(std::move(files)), options_(o) {
        kind_ = frame_source_kind::images;
        description_ = std::move(description);
        frame_count_ = static_cast<std::int64_t>(files_.size());
        options_.channels = 3;
    }

    parse_result probe() {
        parse_result r = read_image(files_.front().path, scratch_, options_);
        if (!r) return r;
        width_ = scratch_.width;
        height_ = scratch_.height;
        return r;
    }

    parse_result next(frame& f, bool& got) override {
        got = false;
        if (pos_ >= files_.size()) return ok_result(description_);
        const image_list_entry& e = files_[pos_++]; // a bad frame is passed over: the next call reads the next one
        parse_result r = read_image(e.path, scratch_, options_);
        if (!r) return r;
        if (scratch_.width != width_ || scratch_.height != height_)
            return fail(e.path, parse_status::invalid_value,
                        "frame is " + std::to_string(scratch_.width) + " x " + std::to_string(scratch_.height) +
                            " but the first frame (" + files_.front().path + ") is " + std::to_string(width_) + " x " +
                            std::to_string(height_));
        f.width = width_;
        f.height = height_;
        f.number = e.number;
        f.index = static_cast<std::int64_t>(pos_ - 1);
        f.name = e.path;
        f.rgb.assign(scratch_.pixels.begin(), scratch_.pixels.end());
        got = true;
        return r;
    }

    parse_result skip(std::int64_t count, std::int64_t& skipped) override {
        const std::size_t left = files_.size() - pos_;
        const std::size_t n = count < 0 ? 0 : std::min(left, static_cast<std::size_t>(count));
        pos_ += n;
        skipped = static_cast<std::int64_t>(n);
        return ok_result(description_);
    }

    parse_result rewind() override {
        pos_ = 0;
        return ok_result(description_);
    }
    bool can_rewind() const noexcept override { return true; }

private:
    std::vector<image_list_entry> files_;
    image_read_options options_;
    image8 scratch_;
    std::size_t pos_ = 0;
};

// --- y4m: a file, stdin, or an ffmpeg pipe -------------------------------------------------

class y4m_source final : public frame_source {
public:
    enum class mode { file, stdin_stream, ffmpeg };

    y4m_source(mode m, std::string path, const frame_source_options& o) : mode_(m), path_(std::move(path)), o_(o) {
        kind_ = m == mode::ffmpeg ? frame_source_kind::video : frame_source_kind::y4m;
    }
    ~y4m_source() override { close(); }

    parse_result start() {
        close();
        std::string source = path_;
        if (mode_ == mode::stdin_stream) {
            f_ = stdin;
            source = "<stdin>";
            description_ = "y4m from stdin";
        } else if (mode_ == mode::file) {
            f_ = std::fopen(path_.c_str(), "rb");
            if (!f_) return fail(path_, parse_status::io_error, std::string("cannot open file: ") + std::strerror(errno));
            description_ = "y4m file " + path_;
        } else {
            const char* td = std::getenv("TMPDIR");
            err_path_ = std::string(td && *td ? td : "/tmp") + "/silo-ffmpeg-XXXXXX";
            std::vector<char> buf(err_path_.begin(), err_path_.end());
            buf.push_back('\0');
            const int fd = ::mkstemp(buf.data());
            if (fd < 0)
                return fail(path_, parse_status::io_error,
                            std::string("cannot create a temporary file for ffmpeg's messages: ") + std::strerror(errno));
            ::close(fd);
            err_path_ = buf.data();
            const std::string cmd = shell_quote(ffmpeg_) + " -hide_banner -loglevel error -nostdin -i " +
                                    shell_quote(path_) +
                                    " -map 0:v:0 -f yuv4mpegpipe -pix_fmt yuv444p - 2>" + shell_quote(err_path_);
            f_ = ::popen(cmd.c_str(), "r");
            if (!f_) return fail(path_, parse_status::io_error, std::string("cannot run ffmpeg: ") + std::strerror(errno));
            description_ = "video " + path_ + " (decoded by ffmpeg)";
        }
        parse_result r = reader_.open(f_, source, o_.y4m);
        if (!r) {
            if (mode_ == mode::ffmpeg) {
                ::pclose(f_); // wait for ffmpeg to exit, so its messages are complete
                f_ = nullptr;
                const std::string msg = ffmpeg_messages();
                close();
                return fail(path_, parse_status::invalid_value,
                            "ffmpeg could not decode this file" + (msg.empty() ? std::string() : ": " + msg));
            }
            return r;
        }
        width_ = reader_.header().width;
        height_ = reader_.header().height;
        if (reader_.header().fps_den > 0) fps_ = double(reader_.header().fps_num) / double(reader_.header().fps_den);
        if (mode_ == mode::file) {
            std::error_code ec;
            const auto size = fs::file_size(path_, ec);
            const std::size_t per = reader_.header().frame_bytes() + 6; // "FRAME\n" + planes
            if (!ec && size >= reader_.header().header_bytes)
                frame_count_ = static_cast<std::int64_t>((size - reader_.header().header_bytes) / per);
        }
        index_ = 0;
        return r;
    }

    void set_ffmpeg(std::string exe) { ffmpeg_ = std::move(exe); }

    parse_result next(frame& f, bool& got) override {
        got = false;
        if (!f_) return fail(path_, parse_status::io_error, "the stream is closed");
        parse_result r = reader_.next(f.rgb, got);
        if (!r) return annotate(r);
        if (!got) return finish_check();
        f.width = width_;
        f.height = height_;
        f.index = index_;
        f.number = index_ + 1;
        f.name.clear();
        ++index_;
        return r;
    }

    parse_result skip(std::int64_t count, std::int64_t& skipped) override {
        skipped = 0;
        for (; skipped < count; ++skipped) {
            bool got = false;
            parse_result r = reader_.skip(got);
            if (!r) return annotate(r);
            if (!got) return finish_check();
            ++index_;
        }
        return ok_result(path_);
    }

    parse_result rewind() override {
        if (mode_ == mode::stdin_stream)
            return fail("<stdin>", parse_status::io_error, "stdin can be read only once (it cannot be rewound)");
        return start();
    }
    bool can_rewind() const noexcept override { return mode_ != mode::stdin_stream; }

private:
    // After a clean end of the y4m stream from ffmpeg: did ffmpeg itself fail?
    parse_result finish_check() {
        if (mode_ != mode::ffmpeg || ended_) return ok_result(path_);
        ended_ = true;
        const int status = ::pclose(f_);
        f_ = nullptr;
        if (status != 0 && index_ == 0) {
            const std::string msg = ffmpeg_messages();
            return fail(path_, parse_status::invalid_value, "ffmpeg failed" + (msg.empty() ? std::string() : ": " + msg));
        }
        return ok_result(path_);
    }

    parse_result annotate(parse_result r) {
        if (mode_ == mode::ffmpeg) {
            const std::string msg = ffmpeg_messages();
            if (!msg.empty()) r.message += " (ffmpeg: " + msg + ")";
        }
        return r;
    }

    std::string ffmpeg_messages() const {
        if (err_path_.empty()) return {};
        std::FILE* e = std::fopen(err_path_.c_str(), "rb");
        if (!e) return {};
        std::string s;
        char buf[512];
        std::size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, e)) > 0 && s.size() < 2000) s.append(buf, n);
        std::fclose(e);
        while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
        for (char& c : s)
            if (c == '\n') c = ' ';
        return s;
    }

    void close() {
        if (f_) {
            if (mode_ == mode::ffmpeg)
                ::pclose(f_);
            else if (mode_ == mode::file)
                std::fclose(f_);
            f_ = nullptr;
        }
        if (!err_path_.empty()) {
            std::remove(err_path_.c_str());
            err_path_.clear();
        }
        ended_ = false;
    }

    mode mode_;
    std::string path_;
    frame_source_options o_;
    std::string ffmpeg_ = "ffmpeg";
    std::string err_path_;
    std::FILE* f_ = nullptr;
    y4m_reader reader_;
    std::int64_t index_ = 0;
    bool ended_ = false;
};

void number_entries(std::vector<image_list_entry>& files) {
    bool all = true;
    for (auto& e : files) {
        e.number = number_in_name(e.path);
        if (e.number < 0) all = false;
    }
    if (all) {
        std::stable_sort(files.begin(), files.end(), [](const image_list_entry& a, const image_list_entry& b) {
            return a.number != b.number ? a.number < b.number : a.path < b.path;
        });
        for (std::size_t i = 1; i < files.size(); ++i)
            if (files[i].number == files[i - 1].number) all = false;
    } else {
        std::sort(files.begin(), files.end(),
                  [](const image_list_entry& a, const image_list_entry& b) { return a.path < b.path; });
    }
    if (!all)
        for (std::size_t i = 0; i < files.size(); ++i) files[i].number = static_cast<std::int64_t>(i) + 1;
}

} // namespace

parse_result frame_source::skip(std::int64_t count, std::int64_t& skipped) {
    frame f;
    skipped = 0;
    for (; skipped < count; ++skipped) {
        bool got = false;
        parse_result r = next(f, got);
        if (!r || !got) return r;
    }
    parse_result ok;
    ok.source = description_;
    return ok;
}

bool find_executable(const std::string& exe, std::string* resolved) {
    if (exe.empty()) return false;
    auto usable = [](const std::string& p) {
        struct stat st;
        return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
    };
    if (exe.find('/') != std::string::npos) {
        if (!usable(exe)) return false;
        if (resolved) *resolved = exe;
        return true;
    }
    const char* path = std::getenv("PATH");
    std::string p = path ? path : "/usr/local/bin:/usr/bin:/bin";
    std::size_t start = 0;
    while (start <= p.size()) {
        std::size_t end = p.find(':', start);
        if (end == std::string::npos) end = p.size();
        std::string dir = p.substr(start, end - start);
        if (dir.empty()) dir = ".";
        const std::string cand = dir + "/" + exe;
        if (usable(cand)) {
            if (resolved) *resolved = cand;
            return true;
        }
        start = end + 1;
    }
    return false;
}

std::string ffmpeg_install_hint() {
    return "install ffmpeg (Debian/Ubuntu: sudo apt-get install ffmpeg; Fedora: sudo dnf install ffmpeg; "
           "macOS: brew install ffmpeg) or point SILO_FFMPEG at it; or give the frames as a folder of PNG/JPEG "
           "images or as a .y4m file";
}

parse_result list_image_files(const std::string& folder_or_glob, std::vector<image_list_entry>& out) {
    out.clear();
    std::error_code ec;
    if (fs::is_directory(folder_or_glob, ec)) {
        for (const auto& de : fs::directory_iterator(folder_or_glob, ec)) {
            if (!de.is_regular_file(ec)) continue;
            const std::string p = de.path().string();
            if (is_image_file_name(p)) out.push_back({p, 0});
        }
        if (ec) return fail(folder_or_glob, parse_status::io_error, "cannot list the folder: " + ec.message());
        if (out.empty())
            return fail(folder_or_glob, parse_status::invalid_value,
                        "the folder has no image files (.png .jpg .jpeg .bmp .pgm .ppm .pnm .tga)");
    } else {
        glob_t g{};
        const int rc = ::glob(folder_or_glob.c_str(), 0, nullptr, &g);
        if (rc == 0)
            for (std::size_t i = 0; i < g.gl_pathc; ++i) {
                const std::string p = g.gl_pathv[i];
                if (fs::is_regular_file(p, ec)) out.push_back({p, 0});
            }
        ::globfree(&g);
        if (out.empty()) return fail(folder_or_glob, parse_status::io_error, "no files match this pattern");
    }
    number_entries(out);
    return ok_result(folder_or_glob);
}

parse_result open_frame_source(const std::string& input, std::unique_ptr<frame_source>& out,
                               const frame_source_options& options) {
    out.reset();
    if (input.empty()) return fail(input, parse_status::io_error, "no input given");
    if (input == "-") {
        auto s = std::make_unique<y4m_source>(y4m_source::mode::stdin_stream, input, options);
        parse_result r = s->start();
        if (r) out = std::move(s);
        return r;
    }
    std::error_code ec;
    const bool is_dir = fs::is_directory(input, ec);
    const bool exists = fs::exists(input, ec);
    if (is_dir || (!exists && has_glob_chars(input))) {
        std::vector<image_list_entry> files;
        parse_result r = list_image_files(input, files);
        if (!r) return r;
        std::string desc = std::to_string(files.size()) + (files.size() == 1 ? " image" : " images") +
                           (is_dir ? " in " : " matching ") + input;
        auto s = std::make_unique<image_source>(std::move(files), desc, options.image);
        r = s->probe();
        if (r) out = std::move(s);
        return r;
    }
    if (!exists) return fail(input, parse_status::io_error, "no such file or folder");
    if (is_image_file_name(input)) {
        std::vector<image_list_entry> files{{input, 0}};
        number_entries(files);
        auto s = std::make_unique<image_source>(std::move(files), "image " + input, options.image);
        parse_result r = s->probe();
        if (r) out = std::move(s);
        return r;
    }
    if (lower_ext(input) == ".y4m") {
        auto s = std::make_unique<y4m_source>(y4m_source::mode::file, input, options);
        parse_result r = s->start();
        if (r) out = std::move(s);
        return r;
    }
    // Anything else: a video for ffmpeg.
    std::string exe;
    if (!find_executable(options.ffmpeg, &exe))
        return fail(input, parse_status::io_error,
                    "decoding this video needs ffmpeg, which was not found" +
                        (options.ffmpeg == "ffmpeg" ? std::string(" on PATH") : " at '" + options.ffmpeg + "'") +
                        ": " + ffmpeg_install_hint());
    auto s = std::make_unique<y4m_source>(y4m_source::mode::ffmpeg, input, options);
    s->set_ffmpeg(exe);
    parse_result r = s->start();
    if (r) out = std::move(s);
    return r;
}

} // namespace silo::io
