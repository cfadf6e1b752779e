// silo-eval: the paper's accuracy metric (§3.1, Fig. 8).
//
//   silo-eval TRACKED/points20.json TRUTH.json [--json] [--frames A:B]
//             [--mirror | --as-labelled] [--root-depth] [--unbiased]
//
// RMS deviation of the 20 points of interest from the truth, per axis:
// horizontal (x), vertical (y) and line of sight (depth).  Depth is known only
// up to a constant from a single view, so the tracked depths are first shifted
// by one constant so that their mean over the whole clip (all points, all
// evaluated frames) equals the truth's, as in the paper.  Frames are matched
// by their "index"; frames present in only one file are counted and reported.
// TRUTH may be silo-render's truth.json or a synthetic foreign-body clip's
// points20.json ({"points": [names], "frames": [{"xyd": ...}]}).  The
// definitions, --mirror, --root-depth and --unbiased are those of
// ../shared/tools/points20-rms.py (silo/io/points_rms.hpp; its summary is the
// "points mean" row); without --mirror or --as-labelled the mirror image is
// kept by silo-eval's own rule (smaller pooled sum of squares).
#include "common/cli.hpp"
#include "common/cli_options.hpp"

#include "silo/io/points_json.hpp"
#include "silo/io/label_changes.hpp"
#include "silo/io/points_rms.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

namespace {

constexpr const char* tool = "silo-eval";

bool parse_long(const std::string& s, long& out) {
    if (s.empty()) return false;
    char* e = nullptr;
    out = std::strtol(s.c_str(), &e, 10);
    return e && !*e;
}

void print_help() {
    std::printf("silo-eval - RMS error of tracked points of interest against the truth (paper §3.1)\n\n"
                "Usage:\n  silo-eval TRACKED.json TRUTH.json [--json] [--frames A:B] [--mirror | --as-labelled]\n"
                "            [--root-depth] [--unbiased]\n\n"
                "TRACKED is silo-track's points20.json: {\"names\": [...], \"frames\": [{\"index\": i, \"points\": [[x, y, depth], ...]}]};\n"
                "TRUTH the same layout (silo-render's truth.json) or a synthetic clip's points20.json\n"
                "({\"points\": [names], \"frames\": [{\"xyd\": [[x, y, depth], ...]}]}, frames numbered from 0).\n"
                "Points are matched by name.  Depth of the tracked points is shifted by one constant so its clip\n"
                "mean equals the truth's.  The clip's kinetic jump (left and right exchanged, depth reflected) casts\n"
                "the same silhouettes in a parallel view; by default it is scored instead when its pooled sum of\n"
                "squares is smaller, and the as-labelled figures are printed too (a swap within the clip is still\n"
                "an error).  Rows: each point; \"points mean\" = the mean of the per-point RMS (the summary of\n"
                "points20-rms.py); \"overall\" = the RMS over all points and frames together.\n"
                "  --json        print the table as JSON\n"
                "  --mirror      choose the labelling as points20-rms.py --mirror does: the kinetic jump when its\n"
                "                summed per-point RMS (all three axes) is smaller, once for the whole clip\n"
                "  --as-labelled never score the clip's kinetic jump (points20-rms.py without --mirror)\n"
                "  --root-depth  depth relative to the pelvis in every frame (clips that move along the line of\n"
                "                sight, which a parallel view cannot see)\n"
                "  --unbiased    remove each point's mean offset over the clip (x, y and depth) first: the motion\n"
                "                error without fixed differences of joint convention and proportion\n"
                "  --frames A:B  only frames with A <= index < B\n\n"
                "The figures of points20-rms.py OURS TRUTH [--mirror] [--root-depth] [--unbiased] are silo-eval's\n"
                "\"points mean\" row with the same options (without --mirror: with --as-labelled).\n"
                "The last line counts left/right label changes of the legs (ankles, knees, toes) and the arms (wrists,\n"
                "elbows, hands) through the clip against the truth, and the share of frames off the clip's majority\n"
                "labelling: the figures of swaps.py TRACKED TRUTH (a frame whose two labellings are within 3 px a point\n"
                "keeps the previous frame's label).\n\n"
                "Examples:\n  silo-eval out/walk/points20.json out/walk-truth/truth.json\n"
                "  silo-eval out/hop/points20.json synth-foreign/hop-131_03-az45/points20.json --mirror --root-depth\n");
}

} // namespace

int main(int argc, char** argv) {
    std::vector<std::string> files;
    bool json = false, as_labelled = false, mirror = false;
    silo::io::points_rms_options opt;
    silo::cli::tool_app app;
    silo::cli::add_flag(app, "--json", json);
    silo::cli::add_flag(app, "--as-labelled", as_labelled);
    silo::cli::add_flag(app, "--mirror", mirror);
    silo::cli::add_flag(app, "--root-depth", opt.root_depth);
    silo::cli::add_flag(app, "--unbiased", opt.unbiased);
    silo::cli::add_value(
        app, "--frames",
        [&opt](const std::string& r) {
            const auto c = r.find(':');
            bool good = c != std::string::npos;
            if (good && c > 0) good = parse_long(r.substr(0, c), opt.first);
            if (good && c + 1 < r.size()) good = parse_long(r.substr(c + 1), opt.last);
            if (!good) throw silo::cli::usage_failure("--frames needs A:B, e.g. 0:100");
        },
        "--frames needs A:B");
    if (auto rc = silo::cli::parse(app, tool, argc, argv, print_help, &files)) return *rc;
    if (files.size() != 2) return silo::cli::usage_error(tool, "expected TRACKED.json and TRUTH.json");
    if (mirror && as_labelled) return silo::cli::usage_error(tool, "--mirror and --as-labelled exclude each other");
    opt.labelling = mirror        ? silo::io::points_labelling::mirror
                    : as_labelled ? silo::io::points_labelling::as_labelled
                                  : silo::io::points_labelling::automatic;
    silo::io::points_file tracked, truth;
    if (const auto r = silo::io::read_points_json(files[0], tracked); !r) return silo::cli::fail(tool, r.description());
    if (const auto r = silo::io::read_points_json(files[1], truth); !r) return silo::cli::fail(tool, r.description());
    silo::io::points_rms_result res;
    std::string err;
    if (!silo::io::score_points(tracked, truth, opt, res, err)) return silo::cli::fail(tool, files[0] + " against " + files[1] + ": " + err);
    // Left and right through the clip (../shared/tools/swaps.py's definition): a swap inside the
    // clip is a limb teleporting across the body, whatever it costs in RMS.
    // Files without the limb names (unnamed points) are scored by RMS alone.
    silo::io::label_change_result labels;
    std::string label_err;
    const bool have_labels = silo::io::count_label_changes(tracked, truth, {}, labels, label_err);
    const silo::io::points_rms_figures& best = res.best;
    const std::size_t npts = res.names.size();

    if (json) {
        std::string o = "{\"frames\": " + std::to_string(res.frames) +
                        ", \"frames_only_in_tracked\": " + std::to_string(res.frames_only_tracked) +
                        ", \"frames_only_in_truth\": " + std::to_string(res.frames_only_truth) + ", \"depth_shift_px\": ";
        silo::cli::append_double(o, best.depth_shift, 8);
        auto triple = [&](const std::array<double, 3>& r3) {
            o += "\"horizontal\": ";
            silo::cli::append_double(o, r3[0], 6);
            o += ", \"vertical\": ";
            silo::cli::append_double(o, r3[1], 6);
            o += ", \"line_of_sight\": ";
            silo::cli::append_double(o, r3[2], 6);
        };
        o += std::string(", \"mirrored\": ") + (res.mirrored ? "true" : "false");
        o += std::string(", \"labelling\": \"") + (mirror ? "mirror" : as_labelled ? "as-labelled" : "automatic") + "\"";
        o += std::string(", \"root_depth\": ") + (opt.root_depth ? "true" : "false");
        o += std::string(", \"unbiased\": ") + (opt.unbiased ? "true" : "false");
        o += ",\n \"as_labelled\": {";
        triple(res.as_labelled.pooled);
        o += "},\n \"overall\": {";
        triple(best.pooled);
        o += "},\n \"mean_over_points\": {";
        triple(best.mean_over_points);
        o += "},\n \"points\": [";
        for (std::size_t k = 0; k < npts; ++k) {
            o += k ? ",\n  {\"name\": " : "\n  {\"name\": ";
            silo::cli::append_json_string(o, res.names[k]);
            o += ", ";
            triple(best.per_point[k]);
            o += "}";
        }
        o += "],\n \"label_changes\": {";
        auto limb = [&](const char* name, const silo::io::limb_label_figures& f, bool last) {
            o += std::string("\"") + name + "\": {\"changes\": " + std::to_string(f.changes) +
                 ", \"frames_off_majority\": " + std::to_string(f.off_majority) + ", \"decided_frames\": " +
                 std::to_string(f.decided) + ", \"share_off_majority\": ";
            silo::cli::append_double(o, f.off_majority_share(), 6);
            o += std::string(", \"majority\": \"") + (f.majority_swapped ? "swapped" : "same") + "\"}" + (last ? "" : ", ");
        };
        if (have_labels) {
            limb("legs", labels.legs, false);
            limb("arms", labels.arms, true);
        }
        o += "}}";
        std::printf("%s\n", o.c_str());
        return 0;
    }
    std::printf("RMS error in pixels over %zu frames (depth shifted by %.2f px to match the truth's mean%s%s)%s\n",
                res.frames, best.depth_shift, opt.root_depth ? "; depth relative to the pelvis" : "",
                opt.unbiased ? "; each point's mean offset removed" : "",
                res.mirrored ? ";\nscored as the clip's kinetic jump (left and right exchanged, depth reflected: the same silhouettes)" : "");
    if (res.frames_only_tracked || res.frames_only_truth)
        std::printf("(frames only in the tracked file: %zu, only in the truth: %zu; not scored)\n", res.frames_only_tracked,
                    res.frames_only_truth);
    std::printf("%-12s %10s %10s %14s\n", "point", "horizontal", "vertical", "line of sight");
    auto row = [](const char* name, const std::array<double, 3>& r3) {
        std::printf("%-12s %10.2f %10.2f %14.2f\n", name, r3[0], r3[1], r3[2]);
    };
    for (std::size_t k = 0; k < npts; ++k) row(res.names[k].c_str(), best.per_point[k]);
    row("points mean", best.mean_over_points);
    if (res.mirrored) row("as labelled", res.as_labelled.pooled);
    row("overall", best.pooled);
    auto limb = [](const silo::io::limb_label_figures& f) {
        std::printf(" %zu changes, %.0f%% frames off the majority (%s)", f.changes, 100.0 * f.off_majority_share(),
                    f.majority_swapped ? "swapped" : "same");
    };
    if (!have_labels) {
        std::printf("label changes: not counted (%s)\n", label_err.c_str());
        return 0;
    }
    std::printf("label changes: legs");
    limb(labels.legs);
    std::printf("; arms");
    limb(labels.arms);
    std::printf("\n");
    return 0;
}
