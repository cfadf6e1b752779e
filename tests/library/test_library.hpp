// tests/library/test_library.hpp - a small library built in memory from bundled trials and opened
// in place, for the tests that need one (each builds it once, with its own options).
#pragma once

#include "support.hpp"

#include "silo/io/library_builder.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/library/silo_file.hpp"

#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

namespace silo::test {

struct test_library {
    silo::io::library_build_options options;
    silo::io::built_library lib;
    std::vector<unsigned char> bytes; ///< the .silo file; `file` and `view` point into it
    silo::silo_file_view file;
    silo::pose_library_view view;
};

/// Built from `trials` (paths below data/mocap/asf-amc, e.g. "09/09_06.amc") with the options
/// `set(options)` leaves (2 threads to start), serialized and opened; the test fails where any step
/// does.  On the heap: the views point into `bytes`.
template <class SetOptions>
std::unique_ptr<test_library> build_test_library(std::initializer_list<const char*> trials, SetOptions&& set) {
    auto r = std::make_unique<test_library>();
    r->options.threads = 2;
    set(r->options);
    std::vector<std::string> files;
    for (const char* t : trials) files.push_back((source_dir() / "data/mocap/asf-amc" / t).string());
    std::string err;
    REQUIRE_MESSAGE(silo::io::build_library(files, r->options, r->lib, err), err);
    r->bytes = silo::io::serialize_library(r->lib, r->options);
    REQUIRE_FALSE(silo::silo_file_view::open(r->bytes.data(), r->bytes.size(), r->file));
    REQUIRE_FALSE(silo::pose_library_view::open(r->file, r->view));
    return r;
}

} // namespace silo::test
