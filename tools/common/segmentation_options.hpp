// tools/common/segmentation_options.hpp - the background, foreground and frame
// options that silo-segment and silo-track share (segmentation_help() lists
// them), their checks, and how they open an INPUT; segmentation_pipeline.hpp
// runs them.
#pragma once

#include "common/cli.hpp"
#include "common/cli_options.hpp"

#include "silo/pipeline/segmentation.hpp"

#include "silo/io/frame_source.hpp"
#include "silo/segment/background_model.hpp"
#include "silo/segment/foreground.hpp"
#include "silo/segment/online_background.hpp"
#include "silo/segment/silhouette_prior.hpp"
#include "silo/segment/two_pass_background.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <iterator>
#include <string>
#include <string_view>
#include <system_error>

namespace silo::cli {

// The options themselves, the frame-size limit and how an INPUT is opened are the pipeline
// layer's (silo/pipeline/segmentation.hpp); this is how a tool reads them.
using silo::pipeline::background_mode;
using silo::pipeline::frame_source_options_for;
using silo::pipeline::max_frame_pixels;
using silo::pipeline::segmentation_options;

/// The help lines of the options add_segmentation_options() (and parse_segmentation_option()) read.
inline const char* segmentation_help() {
    return "Background model:\n"
           "  --background auto      online (the default; measured best over the shared clips, above all where\n"
           "                         someone stands for most of the clip: docs/segmentation.md)\n"
           "  --background online    learns while streaming; the silhouette (grown by a few pixels) is never\n"
           "                         learnt, so a person standing still stays foreground\n"
           "  --background batch     robust per-pixel mean and spread over the whole clip, outliers excluded,\n"
           "                         repaired where someone stood still, estimated again without the people\n"
           "                         found in it (reads the input twice; keeps up to --samples frames in\n"
           "                         memory and says how much)\n"
           "  --background plate:PATH  an empty-scene clip (any INPUT form) is the background, then online\n"
           "  --plate-frames N       the first N frames of INPUT show the empty scene: they are the plate\n"
           "  --adapt | --no-adapt   keep learning online after a batch or plate estimate\n"
           "                         (default: plates adapt, batch does not)\n"
           "  --samples K            frames the batch/plate estimate keeps, 2..64 (default 64, or fewer\n"
           "                         for frames so large that 64 would take over 512 MB)\n"
           "  --two-pass N           batch/plate: estimate again N times without the people found in\n"
           "                         its samples (default 2; 0 = one estimate): a person who stands for a\n"
           "                         good part of the clip no longer widens the model there\n"
           "  --learning-rate A      online learning rate per frame (default 0.01)\n"
           "  --noise-floor L[,C]    smallest spread trusted, grey levels, luma and chroma (default 4,2)\n"
           "\n"
           "Foreground:\n"
           "  --threshold T          deviation from the background, in spreads, where a pixel is undecided (default 5.5)\n"
           "  --chroma-weight W      weight of colour against brightness in the deviation (default 1)\n"
           "  --chroma-support S     0..1: colour that no 4-neighbour shares counts less (JPEG and most video\n"
           "                         carry colour at half resolution, so it bleeds past edges; default 1)\n"
           "  --smoothness S         graph-cut neighbour weight (default 1); 0 = plain threshold, no graph cut\n"
           "  --shadows | --no-shadows  count cast shadows as background (default: on): darker by 0.35..0.8,\n"
           "                         the same colour, and the background's texture showing through\n"
           "  --shadow-texture C     texture match (5x5 correlation) a shadow needs (default 0.5; >1: colour only)\n"
           "  --prior | --no-prior   pixels that have been in the silhouette for over --prior-frames frames in\n"
           "                         a row (someone standing still) need less evidence (default: on)\n"
           "  --prior-frames N       (default 25)\n"
           "  --no-hold              online: learn the pixels around the silhouette too (default: held)\n"
           "  --prior-factor F       the threshold there is F times --threshold (default 0.6)\n"
           "  --no-fill              keep the holes inside silhouettes (default: filled)\n"
           "  --keep largest|all     the largest component (default: one person) or every component\n"
           "  --min-area N[%]        smallest silhouette, pixels or percent of the frame (default 0.1%);\n"
           "                         frames with nothing that large get an empty mask\n"
           "  (a frame that is nearly all foreground - the light changed, the camera moved - keeps its\n"
           "  mask; the summary counts such frames and names the first one)\n"
           "\n"
           "Frames:\n"
           "  --start N              skip the first N frames of INPUT\n"
           "  --frames N             process at most N frames\n"
           "  --ffmpeg PATH          the ffmpeg to use (default: ffmpeg on PATH, or $SILO_FFMPEG)\n"
           "  (frames over 16 Mpixel are refused: scale such video down first)\n";
}

inline bool parse_float(const std::string& s, float& out) {
    if (s.empty()) return false;
    const char* b = s.data();
    const char* e = b + s.size();
    auto [p, ec] = std::from_chars(b, e, out);
    return ec == std::errc() && p == e && std::isfinite(out);
}
inline bool parse_ll(const std::string& s, long long& out) {
    if (s.empty()) return false;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && p == s.data() + s.size();
}

/// The options of segmentation_help() that take a value, and its flags.
inline constexpr std::string_view segmentation_value_options[] = {
    "--background", "--plate-frames", "--samples",  "--learning-rate", "--noise-floor", "--threshold",
    "--chroma-weight", "--smoothness", "--shadow-texture", "--prior-factor", "--prior-frames", "--chroma-support",
    "--two-pass", "--keep", "--min-area", "--start", "--frames", "--ffmpeg"};
inline constexpr std::string_view segmentation_flags[] = {"--adapt",  "--no-adapt", "--shadows", "--no-shadows",
                                                          "--prior",  "--no-prior", "--no-hold", "--no-fill"};

/// Set the flag `s` (one of segmentation_flags) in `a`.  @return false if `s` is none of them
inline bool set_segmentation_flag(std::string_view s, segmentation_options& a) {
    if (s == "--adapt")
        a.adapt = 1;
    else if (s == "--no-adapt")
        a.adapt = 0;
    else if (s == "--shadows")
        a.fg.shadows = true;
    else if (s == "--no-shadows")
        a.fg.shadows = false;
    else if (s == "--prior")
        a.use_prior = true;
    else if (s == "--no-prior")
        a.use_prior = false;
    else if (s == "--no-hold")
        a.hold = false;
    else if (s == "--no-fill")
        a.fg.fill_holes = false;
    else
        return false;
    return true;
}

/// Read the value `v` of the option `s` (one of segmentation_value_options) into `a`.
/// @return empty, or the usage error's message for a bad value
inline std::string set_segmentation_value(std::string_view s, const std::string& v, segmentation_options& a) {
    auto bad = [&](const char* what) { return "option " + std::string(s) + ": '" + v + "' is not " + what; };
    if (s == "--background") {
        if (v == "auto")
            a.mode = background_mode::auto_;
        else if (v == "batch")
            a.mode = background_mode::batch;
        else if (v == "online")
            a.mode = background_mode::online;
        else if (v.rfind("plate:", 0) == 0 && v.size() > 6) {
            a.mode = background_mode::plate_file;
            a.plate = v.substr(6);
        } else
            return bad("auto, batch, online or plate:PATH");
    } else if (s == "--plate-frames") {
        if (!parse_ll(v, a.plate_frames) || a.plate_frames < 1) return bad("a positive frame count");
    } else if (s == "--samples") {
        long long k = 0;
        if (!parse_ll(v, k) || k < 2 || k > silo::batch_background::max_samples_limit) return bad("a count 2..64");
        a.samples = static_cast<int>(k);
        a.samples_given = true;
    } else if (s == "--learning-rate") {
        if (!parse_float(v, a.online.learning_rate) || a.online.learning_rate <= 0 || a.online.learning_rate > 1)
            return bad("a rate in (0, 1]");
    } else if (s == "--noise-floor") {
        const std::size_t comma = v.find(',');
        float l = 0, c = 0;
        if (!parse_float(v.substr(0, comma), l) || l <= 0) return bad("L or L,C with positive grey levels");
        c = l / 2;
        if (comma != std::string::npos && (!parse_float(v.substr(comma + 1), c) || c <= 0))
            return bad("L or L,C with positive grey levels");
        a.batch.floor = a.online.floor = silo::spread_floor{l, c};
    } else if (s == "--threshold") {
        if (!parse_float(v, a.fg.threshold) || a.fg.threshold <= 0) return bad("a positive number");
        a.batch.ghost_threshold = a.fg.threshold;
    } else if (s == "--chroma-weight") {
        if (!parse_float(v, a.fg.chroma_weight) || a.fg.chroma_weight < 0) return bad("a number >= 0");
        a.batch.chroma_weight = a.fg.chroma_weight;
    } else if (s == "--smoothness") {
        if (!parse_float(v, a.fg.smoothness) || a.fg.smoothness < 0) return bad("a number >= 0");
    } else if (s == "--shadow-texture") {
        if (!parse_float(v, a.fg.shadow_texture) || a.fg.shadow_texture < -1) return bad("a correlation (-1..1, or above 1 for none)");
    } else if (s == "--prior-factor") {
        if (!parse_float(v, a.fg.prior_factor) || a.fg.prior_factor <= 0 || a.fg.prior_factor > 1) return bad("a factor in (0, 1]");
    } else if (s == "--prior-frames") {
        long long k = 0;
        if (!parse_ll(v, k) || k < 0 || k > 65000) return bad("a frame count 0..65000");
        a.prior.persist_frames = static_cast<int>(k);
    } else if (s == "--chroma-support") {
        if (!parse_float(v, a.fg.chroma_support) || a.fg.chroma_support < 0 || a.fg.chroma_support > 1) return bad("a number 0..1");
    } else if (s == "--two-pass") {
        long long k = 0;
        if (!parse_ll(v, k) || k < 0 || k > 8) return bad("a count 0..8");
        a.two_pass.passes = static_cast<int>(k);
    } else if (s == "--keep") {
        if (v == "largest")
            a.fg.keep = silo::keep_mode::largest;
        else if (v == "all")
            a.fg.keep = silo::keep_mode::all;
        else
            return bad("largest or all");
    } else if (s == "--min-area") {
        if (!v.empty() && v.back() == '%') {
            if (!parse_float(v.substr(0, v.size() - 1), a.min_area_pct) || a.min_area_pct < 0 || a.min_area_pct > 100)
                return bad("a pixel count or a percentage");
        } else {
            long long n = 0;
            if (!parse_ll(v, n) || n < 1 || n > 1000000000) return bad("a pixel count or a percentage");
            a.fg.min_area = static_cast<int>(n);
        }
    } else if (s == "--start") {
        if (!parse_ll(v, a.start) || a.start < 0) return bad("a frame count >= 0");
    } else if (s == "--frames") {
        if (!parse_ll(v, a.frames) || a.frames < 1) return bad("a positive frame count");
    } else if (s == "--ffmpeg") {
        a.ffmpeg = v;
    }
    return {};
}

/// segmentation_help()'s options on a CLI11 command line (common/cli_options.hpp); after
/// parsing, finish_segmentation_options().
inline void add_segmentation_options(CLI::App& app, segmentation_options& a) {
    for (const std::string_view name : segmentation_value_options) {
        add_value(app, std::string(name), [name, &a](const std::string& v) {
            std::string error = set_segmentation_value(name, v, a);
            if (!error.empty()) throw usage_failure(std::move(error));
        });
    }
    for (const std::string_view name : segmentation_flags)
        add_flag(app, std::string(name), [name, &a] { set_segmentation_flag(name, a); });
}

/// The same for a hand-written argument loop (silo-track's, until it moves to CLI11): if argv[i]
/// is one of segmentation_help()'s options, read it (and its value, advancing i) and set
/// `handled`.  @return 0, or the exit code of a usage error (already printed)
inline int parse_segmentation_option(std::string_view tool, int argc, char** argv, int& i, segmentation_options& a,
                                     bool& handled) {
    const std::string s = argv[i];
    handled = true;
    if (set_segmentation_flag(s, a)) return 0;
    const auto& names = segmentation_value_options;
    if (std::find(std::begin(names), std::end(names), s) == std::end(names)) {
        handled = false;
        return 0;
    }
    if (i + 1 >= argc) return usage_error(tool, "option " + s + " needs a value");
    const std::string error = set_segmentation_value(s, argv[++i], a);
    return error.empty() ? 0 : usage_error(tool, error);
}

/// After parsing: combine --plate-frames with --background, default the ffmpeg.  @return 0 or a usage error's code
inline int finish_segmentation_options(std::string_view tool, segmentation_options& a) {
    if (a.plate_frames > 0) {
        if (a.mode != background_mode::auto_) return usage_error(tool, "--plate-frames cannot be combined with --background");
        a.mode = background_mode::plate_frames;
    }
    if (a.ffmpeg.empty()) {
        const char* env = std::getenv("SILO_FFMPEG");
        a.ffmpeg = env && *env ? env : "ffmpeg";
    }
    return 0;
}


} // namespace silo::cli
