// silo-stream over a long stream (issue 21, "hours of stream"), run as a user runs it:
// silo-synth-y4m | silo-stream, the lines read as they come.  Every frame in gives one line out,
// in order, with no nan; the peak RSS does not grow after the first minute; CPU time per frame
// is steady; the figure is tracked where it is in view and not where nobody is.  The hour-long
// version is bench/stream_soak.py (figures in BENCHMARKS.md); this is its few-minute version.
// And bad frames - cut short, a header that is not FRAME, a second stream header (another frame
// size), a frame of another size - end the stream with the frame number and byte offset on
// stderr and exit 1, keeping every line before them: the lines of the frames before a bad one
// are those of the stream cut before it, byte for byte.
#include "support.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace fs = std::filesystem;

namespace {

using silo::test::sanitized;

std::string tool(const char* name) { return "'" + (silo::test::tools_dir() / name).string() + "' "; }
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

constexpr int fps = 25;
constexpr std::size_t cycle = 30 * fps;          // silo-synth-y4m's schedule repeats every 30 s
constexpr std::size_t fields = 1 + 38 + 1 + 60;  // frame, 38 parameters, tracked, 20 points x y depth
constexpr std::size_t frame_bytes = 6 + 320 * 240 * 3 / 2; // "FRAME\n" + C420 planes

// A small library (two walks, 12 azimuths: a second to build).
fs::path small_library(const fs::path& dir) {
    const fs::path src = silo::test::source_dir(), lib = dir / "walk.silo";
    const auto r = silo::test::run_command(tool("silo-pack") + q(src / "data/mocap/asf-amc/02/02_01.amc") + " " +
                                           q(src / "data/mocap/asf-amc/05/05_01.amc") + " --azimuths 12 --quiet -o " + q(lib));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    return lib;
}

struct vm {
    long rss = -1, hwm = -1; // KiB
};
vm read_vm(pid_t pid) {
    vm v;
    std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/status").c_str(), "r");
    if (!f) return v;
    char line[256];
    while (std::fgets(line, sizeof line, f)) {
        if (!std::strncmp(line, "VmRSS:", 6)) v.rss = std::strtol(line + 6, nullptr, 10);
        if (!std::strncmp(line, "VmHWM:", 6)) v.hwm = std::strtol(line + 6, nullptr, 10);
    }
    std::fclose(f);
    return v;
}
double read_cpu_seconds(pid_t pid) { // utime + stime
    std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
    if (!f) return -1;
    char buf[1024];
    const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
    std::fclose(f);
    buf[n] = 0;
    const char* p = std::strrchr(buf, ')');
    if (!p) return -1;
    p += 2;
    for (int field = 0; field < 11 && p; ++field) p = std::strchr(p, ' ') ? std::strchr(p, ' ') + 1 : nullptr;
    if (!p) return -1;
    char* e = nullptr;
    const double ut = std::strtod(p, &e), st = std::strtod(e, nullptr);
    return (ut + st) / double(::sysconf(_SC_CLK_TCK));
}

struct soak_figures {
    std::size_t frames = 0, lines = 0, malformed = 0, nonfinite = 0;
    std::size_t in_view = 0, tracked_in_view = 0, nobody = 0, tracked_nobody = 0;
    bool running_after_first_minute = false; // lines arrive while the stream runs (flushed)
    long rss_first_minute = -1, hwm_first_minute = -1, hwm_last = -1, rss_max_later = -1, maxrss_exit = -1;
    std::vector<double> cpu_ms_per_frame; // per whole cycle
    int stream_exit = -1, synth_exit = -1;
};

// Frame f's place in the schedule (silo-synth-y4m --describe): the figure wholly in view (walking
// across 6-10 s, standing 20-22 s), or nobody in view (well inside the empty stretches).
bool wholly_in_view(std::size_t f) {
    const double t = double(f % cycle) / fps;
    return (t >= 6 && t < 10) || (t >= 20 && t < 22);
}
bool nobody_in_view(std::size_t f) {
    const double t = double(f % cycle) / fps;
    return (t >= 1 && t < 3.5) || (t >= 12.5 && t < 14.5) || (t >= 27.5);
}

// silo-synth-y4m --seconds S | silo-stream -l LIB, silo-stream's stdout read here line by line,
// its /proc entries sampled as the lines come.
soak_figures soak(const fs::path& lib, int seconds, const fs::path& stderr_file) {
    soak_figures r;
    r.frames = std::size_t(seconds) * fps;
    int a[2], b[2];
    REQUIRE(::pipe2(a, O_CLOEXEC) == 0);
    REQUIRE(::pipe2(b, O_CLOEXEC) == 0);
    const std::string synth = (silo::test::tools_dir() / "silo-synth-y4m").string(),
                      stream = (silo::test::tools_dir() / "silo-stream").string(), secs = std::to_string(seconds),
                      lib_s = lib.string(), err_s = stderr_file.string();
    posix_spawn_file_actions_t fa1, fa2;
    posix_spawn_file_actions_init(&fa1);
    posix_spawn_file_actions_adddup2(&fa1, a[1], 1);
    posix_spawn_file_actions_init(&fa2);
    posix_spawn_file_actions_adddup2(&fa2, a[0], 0);
    posix_spawn_file_actions_adddup2(&fa2, b[1], 1);
    posix_spawn_file_actions_addopen(&fa2, 2, err_s.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const char* argv1[] = {synth.c_str(), "--seconds", secs.c_str(), "--seed", "3", nullptr};
    const char* argv2[] = {stream.c_str(), "-l", lib_s.c_str(), nullptr};
    pid_t p1 = -1, p2 = -1;
    REQUIRE(::posix_spawn(&p1, synth.c_str(), &fa1, nullptr, const_cast<char* const*>(argv1), environ) == 0);
    REQUIRE(::posix_spawn(&p2, stream.c_str(), &fa2, nullptr, const_cast<char* const*>(argv2), environ) == 0);
    posix_spawn_file_actions_destroy(&fa1);
    posix_spawn_file_actions_destroy(&fa2);
    ::close(a[0]);
    ::close(a[1]);
    ::close(b[1]);
    std::FILE* in = ::fdopen(b[0], "r");
    REQUIRE(in);

    const std::size_t minute = std::size_t(60 * fps);
    char* buf = nullptr;
    std::size_t cap = 0;
    ssize_t len;
    double cpu_mark = 0;
    while ((len = ::getline(&buf, &cap, in)) > 0) {
        std::size_t n = 0;
        bool finite = true, ok = buf[len - 1] == '\n';
        double frame = -1, tracked = -1;
        for (char* p = buf; ok && *p && *p != '\n';) {
            char* e = nullptr;
            const double v = std::strtod(p, &e);
            if (e == p) {
                ok = false;
                break;
            }
            finite = finite && std::isfinite(v);
            if (n == 0) frame = v;
            if (n == 39) tracked = v;
            ++n;
            p = *e == ',' ? e + 1 : e;
        }
        const std::size_t f = r.lines;
        if (!ok || n != fields || frame != double(f)) ++r.malformed;
        r.nonfinite += !finite;
        if (wholly_in_view(f)) ++r.in_view, r.tracked_in_view += tracked == 1;
        if (nobody_in_view(f)) ++r.nobody, r.tracked_nobody += tracked == 1;
        ++r.lines;
        if (r.lines % fps == 0) {
            const vm v = read_vm(p2);
            if (v.hwm > 0) r.hwm_last = v.hwm;
            if (r.lines <= minute) r.rss_first_minute = std::max(r.rss_first_minute, v.rss);
            else r.rss_max_later = std::max(r.rss_max_later, v.rss);
            if (r.lines == minute) {
                r.hwm_first_minute = v.hwm;
                int st = 0;
                r.running_after_first_minute = ::waitpid(p2, &st, WNOHANG) == 0;
            }
        }
        if (r.lines % cycle == 0) {
            const double c = read_cpu_seconds(p2);
            if (c >= 0) r.cpu_ms_per_frame.push_back(1000 * (c - cpu_mark) / double(cycle));
            cpu_mark = c;
        }
    }
    std::free(buf);
    std::fclose(in);
    int st = 0;
    struct rusage ru {};
    REQUIRE(::wait4(p2, &st, 0, &ru) == p2);
    r.stream_exit = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.maxrss_exit = ru.ru_maxrss;
    REQUIRE(::waitpid(p1, &st, 0) == p1);
    r.synth_exit = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

std::string read_all(const fs::path& p) { return silo::test::read_text(p); }

void write_bytes(const fs::path& p, const std::string& s) {
    std::FILE* f = std::fopen(p.string().c_str(), "wb");
    REQUIRE(f);
    std::fwrite(s.data(), 1, s.size(), f);
    std::fclose(f);
}

std::size_t count_lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

} // namespace

TEST_CASE("silo-stream soak: minutes of synthetic y4m on the fly, one line per frame, no nan, constant memory, steady time") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-stream-soak");
    const fs::path lib = small_library(dir);
    // Three minutes (4500 frames, 6 cycles of the schedule); two under a sanitizer (slower).
    const int seconds = sanitized ? 120 : 180;
    const soak_figures r = soak(lib, seconds, dir / "stream.err");
    const std::string err = read_all(dir / "stream.err");
    CHECK_MESSAGE(r.stream_exit == 0, err);
    CHECK(err.empty());
    CHECK(r.synth_exit == 0);
    CHECK(r.lines == r.frames);
    CHECK(r.malformed == 0);
    CHECK(r.nonfinite == 0);
    CHECK(r.running_after_first_minute);
    // Tracking: the figure where it is in view, nobody where nobody is.
    CHECK(r.in_view > 0);
    CHECK(double(r.tracked_in_view) >= 0.9 * double(r.in_view));
    CHECK(r.nobody > 0);
    CHECK(double(r.tracked_nobody) <= 0.02 * double(r.nobody));
    // Memory: the kernel's RSS counters are approximate by tens of KiB; 128 KiB is 32 pages.
    // (A sanitizer's allocator keeps freed memory in quarantine: reported, not checked.)
    const long tolerance_kib = 128;
    // Not ru_maxrss: posix_spawn runs the child in the parent's memory until exec, and Linux keeps
    // that memory's high-water mark in the child's ru_maxrss, so it reports this test binary's own
    // size when the suite has grown it (seen: 23 MB against silo-stream's 15 MB).  Reported only.
    const long hwm_end = r.hwm_last;
    MESSAGE("silo-stream soak, " << r.frames << " frames (" << seconds << " s of stream), " << r.lines << " lines: VmRSS "
            << r.rss_first_minute << " KiB max in the first minute, " << r.rss_max_later << " KiB max after it; VmHWM "
            << r.hwm_first_minute << " KiB after the first minute, " << r.hwm_last << " KiB at the last line read, ru_maxrss "
            << r.maxrss_exit << " KiB at exit; tracked in view " << r.tracked_in_view << "/" << r.in_view << ", nobody "
            << r.tracked_nobody << "/" << r.nobody);
    REQUIRE(r.hwm_first_minute > 0);
    if (!sanitized) CHECK(hwm_end - r.hwm_first_minute <= tolerance_kib);
    // Time: CPU per frame of each whole cycle (the same motion in each) within 2x of the median
    // (loose: CI machines are shared; bench/stream_soak.py holds the hour to 1.25x).
    REQUIRE(r.cpu_ms_per_frame.size() == r.frames / cycle);
    std::vector<double> sorted = r.cpu_ms_per_frame;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    std::string per_cycle;
    for (double c : r.cpu_ms_per_frame) per_cycle += " " + std::to_string(c).substr(0, 5);
    MESSAGE("CPU ms per frame, each 30 s cycle:" << per_cycle);
    for (double c : r.cpu_ms_per_frame) {
        CHECK(c <= 2 * median);
        CHECK(c >= median / 2);
    }
    fs::remove_all(dir);
}

TEST_CASE("silo-stream: a bad frame ends the stream with its frame number and byte offset; every line before it is kept") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-stream-bad");
    const fs::path lib = small_library(dir);
    auto r = silo::test::run_command(tool("silo-synth-y4m") + "--frames 160 --seed 5 > " + q(dir / "good.y4m"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const std::string good = read_all(dir / "good.y4m");
    const std::size_t header = good.find('\n') + 1;
    REQUIRE(good.size() == header + 160 * frame_bytes);
    const std::size_t kept = 150, at = header + kept * frame_bytes; // the bad frame is the 151st (1-based), at byte `at`
    const std::string before = good.substr(0, at), after = good.substr(at);

    // The lines of a clean stream of the 150 frames before the bad one.
    write_bytes(dir / "cut.y4m", before);
    r = silo::test::run_command(tool("silo-stream") + "-l " + q(lib) + " < " + q(dir / "cut.y4m") + " > " + q(dir / "cut.txt"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const std::string reference = read_all(dir / "cut.txt");
    REQUIRE(count_lines(reference) == kept);

    auto run = [&](const std::string& name, const std::string& bytes, int& exit_code, std::string& out, std::string& err) {
        write_bytes(dir / (name + ".y4m"), bytes);
        // (In braces: run_command joins the command's stderr to its stdout after it.)
        const auto rr = silo::test::run_command("{ " + tool("silo-stream") + "-l " + q(lib) + " < " + q(dir / (name + ".y4m")) +
                                                " > " + q(dir / (name + ".txt")) + " 2> " + q(dir / (name + ".err")) + "; }");
        exit_code = rr.exit_code;
        out = read_all(dir / (name + ".txt"));
        err = read_all(dir / (name + ".err"));
    };
    const std::string off = std::to_string(at);
    struct bad_case {
        const char* name;
        std::string bytes;
        std::string message; // on stderr, after "silo-stream: error: <stdin>: "
    };
    const std::vector<bad_case> cases = {
        {"truncated", before + after.substr(0, 6 + 5000),
         "frame 151 at byte offset " + off + " is truncated: 5000 of 115200 bytes of picture data"},
        {"cut-in-frame-word", before + "FRA", "frame 151 header at byte offset " + off + ": the stream ends inside its 'FRAME'"},
        {"no-newline", before + "FRAME", "frame 151 header at byte offset " + off + ": the stream ends before its newline"},
        {"garbage-header", before + "GARBAGE\n" + after.substr(6),
         "frame 151 header at byte offset " + off + ": expected 'FRAME', found 'GARBAGE?' (after frame 150's 115200 bytes of "
                                                   "picture data: a frame of another size, or a corrupt stream)"},
        {"new-size", before + "YUV4MPEG2 W640 H480 F25:1 C420jpeg\n" + "FRAME\n" + std::string(640 * 480 * 3 / 2, '\x80'),
         "frame 151 header at byte offset " + off +
             ": a new stream header 'YUV4MPEG2 W640 H480 F25:1 C420jpeg' where a FRAME was expected: the frame size changes "
             "from 320x240 to 640x480 mid-stream, which one y4m stream cannot do"},
        {"concatenated", before + good, // cat a.y4m b.y4m: the same size
         "frame 151 header at byte offset " + off + ": a new stream header '" + good.substr(0, 40) + // (40 bytes shown)
             "...' where a FRAME was expected (concatenated streams?): one y4m stream has one header; this one's frames are 320x240"},
    };
    for (const bad_case& c : cases) {
        const std::string name = c.name;
        CAPTURE(name);
        int code = 0;
        std::string out, err;
        run(name, c.bytes, code, out, err);
        CHECK(code == 1);
        // Every frame before the bad one, finished as at a clean end (compared as a bool: not
        // 125 KB of lines in a failure message).
        const bool lines_of_the_clean_cut = out == reference;
        CHECK_MESSAGE(lines_of_the_clean_cut, count_lines(out) << " lines, " << out.size() << " bytes; expected " << kept
                                                                 << " lines, " << reference.size() << " bytes");
        CHECK_MESSAGE(err.find("silo-stream: error: <stdin>: " + c.message + "\n") == 0, err);
        CHECK(err.find("the stream ends there: 150 frames were read before it and 150 lines printed (frames 0..149)") !=
              std::string::npos);
    }

    // A frame of another size with no header to say so (the 151st 1000 bytes short): the reader
    // takes 1000 bytes of the next frame for it and finds no FRAME where the 152nd should begin.
    {
        int code = 0;
        std::string out, err;
        run("short-frame", before + after.substr(0, frame_bytes - 1000) + after.substr(frame_bytes), code, out, err);
        CHECK(code == 1);
        CHECK(count_lines(out) == kept + 1);
        CHECK(out.compare(0, 100, reference, 0, 100) == 0);
        CHECK_MESSAGE(err.find("frame 152 header at byte offset " + std::to_string(at + frame_bytes) + ": expected 'FRAME'") !=
                          std::string::npos,
                      err);
        CHECK(err.find("after frame 151's 115200 bytes of picture data: a frame of another size, or a corrupt stream") !=
              std::string::npos);
    }
    // No frames at all: a header alone ends cleanly with no lines; an empty stdin is an error.
    {
        int code = 0;
        std::string out, err;
        run("header-only", good.substr(0, header), code, out, err);
        CHECK(code == 0);
        CHECK(out.empty());
        CHECK(err.empty());
        run("empty", "", code, out, err);
        CHECK(code == 1);
        CHECK(out.empty());
        CHECK(err.find("empty stream") != std::string::npos);
    }
    fs::remove_all(dir);
}

TEST_CASE("silo-synth-y4m: the same bytes for the same options, other noise for another seed, --describe") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-synth-y4m");
    for (const char* name : {"a", "b"}) {
        const auto r = silo::test::run_command(tool("silo-synth-y4m") + "--frames 30 --seed 9 > " + q(dir / (std::string(name) + ".y4m")));
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    }
    auto r = silo::test::run_command(tool("silo-synth-y4m") + "--frames 30 --seed 10 > " + q(dir / "c.y4m"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const std::string a = read_all(dir / "a.y4m"), b = read_all(dir / "b.y4m"), c = read_all(dir / "c.y4m");
    CHECK(a.size() == a.find('\n') + 1 + 30 * frame_bytes);
    CHECK(a.rfind("YUV4MPEG2 W320 H240 F25:1 ", 0) == 0);
    const bool same_seed_same_bytes = a == b, other_seed_other_bytes = a != c; // (not the megabytes in a failure message)
    CHECK(same_seed_same_bytes);
    CHECK(a.size() == c.size());
    CHECK(other_seed_other_bytes);
    r = silo::test::run_command(tool("silo-synth-y4m") + "--minutes 60 --describe");
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("\"frames\": 90000") != std::string::npos);
    CHECK(r.output.find("\"cycle_frames\": 750") != std::string::npos);
    CHECK(silo::test::run_command(tool("silo-synth-y4m") + "--frames 0").exit_code == 2);
    CHECK(silo::test::run_command(tool("silo-synth-y4m") + "--help").output.find("Examples:") != std::string::npos);
    fs::remove_all(dir);
}
