// silo/pipeline/stage_messages.hpp - how the pipeline layer tells its caller what went wrong and
// what it is doing, without printing anything itself.
//
//   pipeline_error   the message (and a hint) of a failed step; the tools print
//                    "tool: error: message" / "tool: hint: hint" and exit 1
//   stage_messages   notes for the user and progress of long steps, both optional
//
// WHY: a library that writes to stderr is a library an application cannot use quietly, and the
// tools' exact messages stay theirs to format.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <utility>

namespace silo::pipeline {

struct pipeline_error {
    std::string message, hint;
    /// Set both and return false, so `return error.set("...")` reads as what it is.
    bool set(std::string m, std::string h = {}) {
        message = std::move(m);
        hint = std::move(h);
        return false;
    }
};

struct stage_messages {
    std::function<void(const std::string& line)> note;  ///< e.g. "online background: ..."; unset: silent
    /// Progress of a long step (label, done so far, total or 0 when unknown); finished: done == total
    /// or a call with done == SIZE_MAX.  Unset: silent.
    std::function<void(const std::string& label, std::size_t done, std::size_t total)> progress;

    void say(const std::string& line) const {
        if (note) note(line);
    }
    void step(const std::string& label, std::size_t done, std::size_t total) const {
        if (progress) progress(label, done, total);
    }
    void done(const std::string& label) const {
        if (progress) progress(label, std::size_t(-1), 0);
    }
};

} // namespace silo::pipeline
