// silo/pipeline/library_file.hpp - a .silo library opened for tracking: the file mapped in place
// (nothing copied), its header and tables checked, the pose library's view over it.
//
//   silo::pipeline::library_file lib;
//   if (!lib.open("default.silo", error)) ...;   // error names the file and what is wrong
//   tracker.start(lib.view(), ...);
#pragma once

#include "silo/pipeline/stage_messages.hpp"

#include "silo/io/silo_file_writer.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/library/silo_file.hpp"

#include <string>

namespace silo::pipeline {

class library_file {
public:
    bool open(const std::string& path, pipeline_error& error) {
        std::string err;
        if (!mapped_.open(path, err)) return error.set(err);
        if (const silo::silo_file_error e = silo::silo_file_view::open(mapped_.data(), mapped_.size(), file_))
            return error.set(silo::io::describe(e, path));
        if (const silo::library_error e = silo::pose_library_view::open(file_, view_)) return error.set(silo::io::describe(e, path));
        return true;
    }
    /// Valid while this object lives.
    const silo::pose_library_view& view() const { return view_; }

private:
    silo::io::mapped_file mapped_;
    silo::silo_file_view file_;
    silo::pose_library_view view_;
};

} // namespace silo::pipeline
