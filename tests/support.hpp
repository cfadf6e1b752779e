// Test support: where the bundled and the shared data live.
//
// Paths are absolute (compiled in), so the suite never depends on the working
// directory.  `../shared` beside the checkout is optional: tests that need it
// call shared_dir() and skip, saying so, when it is absent.  SILO_SHARED_DIR in
// the environment overrides the default location.
#pragma once

#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace silo::test {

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

} // namespace silo::test
