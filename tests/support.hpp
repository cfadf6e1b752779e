// Test support: where the bundled and the shared data live.
//
// Paths are absolute (compiled in), so the suite never depends on the working
// directory.  `../shared` beside the checkout is optional: tests that need it
// call shared_dir() and skip, saying so, when it is absent.  SILO_SHARED_DIR in
// the environment overrides the default location.
#pragma once

#include <doctest/doctest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace silo::test {

/// Built with a sanitizer (GCC's macro, clang's feature test): memory and time limits loosen.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool sanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
inline constexpr bool sanitized = true;
#else
inline constexpr bool sanitized = false;
#endif
#else
inline constexpr bool sanitized = false;
#endif

inline std::filesystem::path source_dir() { return SILO_SOURCE_DIR; }
inline std::filesystem::path data_dir() { return source_dir() / "tests" / "data"; }
inline std::filesystem::path tools_dir() { return SILO_TOOLS_DIR; }

/// The shared data folder, or an empty path when it is not there.
inline std::filesystem::path shared_dir() {
    if (const char* env = std::getenv("SILO_SHARED_DIR"); env && *env) {
        if (std::filesystem::is_directory(env)) return env;
        return {};
    }
    const std::filesystem::path p = source_dir().parent_path() / "shared";
    if (std::filesystem::is_directory(p / "data")) return p;
    return {};
}

/// Message for MESSAGE() when a shared-data case is skipped.
inline std::string no_shared_message() {
    return "../shared not found (set SILO_SHARED_DIR): skipping the cases that use the shared CMU data";
}

inline std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Exit code and combined stdout + stderr of a shell command.
struct run_result {
    int exit_code = -1;
    std::string output;
};

/// Run `command` through the shell (stderr joined to stdout), as a user runs a tool.
inline run_result run_command(const std::string& command) {
    run_result r;
    std::FILE* p = ::popen((command + " 2>&1").c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf{};
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
    const int status = ::pclose(p);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

/// A new, empty folder under the system temp dir, unique to this process.
inline std::filesystem::path fresh_temp_dir(const std::string& name) {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / (std::string("silo-test-") + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

/// The default library (`silo-pack data/mocap`, the file named default.silo), built once per run.
inline const std::filesystem::path& default_library() {
    static const std::filesystem::path lib = [] {
        const std::filesystem::path p = fresh_temp_dir("default-lib") / "default.silo";
        const run_result r = run_command("'" + (tools_dir() / "silo-pack").string() + "' '" + (source_dir() / "data/mocap").string() +
                                         "' --quiet -o '" + p.string() + "'");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        return p;
    }();
    return lib;
}

/// The shared CASIA-B clips' folder when it and ffmpeg (to decode them) are there; else an empty
/// path, and `skip` says why (for MESSAGE()).
inline std::filesystem::path casia_b_dir(std::string& skip) {
    const std::filesystem::path shared = shared_dir(), casia = shared / "data/video/casia-b";
    if (shared.empty() || !std::filesystem::exists(casia / "001-bkgrd-090.avi")) {
        skip = no_shared_message();
        return {};
    }
    if (run_command("command -v ffmpeg").exit_code != 0) {
        skip = "ffmpeg not installed (scripts/install-deps.sh --with-video): skipping the CASIA-B clips";
        return {};
    }
    return casia;
}

} // namespace silo::test
