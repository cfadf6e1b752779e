// silo-eval: the paper's accuracy metric (§3.1, Fig. 7).
//
//   silo-eval TRACKED/points20.json TRUTH.json [--json] [--frames A:B]
//
// RMS deviation of the 20 points of interest from the truth, per axis:
// horizontal (x), vertical (y) and line of sight (depth).  Depth is known only
// up to a constant from a single view, so the tracked depths are first shifted
// by one constant so that their mean over the whole clip (all points, all
// evaluated frames) equals the truth's, as in the paper.  Frames are matched
// by their "index"; frames present in only one file are counted and reported.
#include "common/cli.hpp"

#include "silo/io/points_json.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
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
                "Usage:\n  silo-eval TRACKED.json TRUTH.json [--json] [--frames A:B]\n\n"
                "Both files use the points20.json layout: {\"names\": [...], \"frames\": [{\"index\": i, \"points\": [[x, y, depth], ...]}]}.\n"
                "Depth of the tracked points is shifted by one constant so its clip mean equals the truth's.\n"
                "The whole clip's kinetic jump (left and right exchanged, depth reflected) casts the same\n"
                "silhouettes in a parallel view; when it fits the truth better it is scored instead and\n"
                "the as-labelled figures are printed too (a swap within the clip is still an error).\n"
                "  --json        print the table as JSON\n"
                "  --as-labelled never score the clip's kinetic jump\n"
                "  --frames A:B  only frames with A <= index < B\n\n"
                "Example:\n  silo-eval out/walk/points20.json out/walk-truth/truth.json\n");
}

} // namespace

int main(int argc, char** argv) {
    std::vector<std::string> files;
    bool json = false, mirror_ok = true;
    long lo = std::numeric_limits<long>::min(), hi = std::numeric_limits<long>::max();
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            print_help();
            return 0;
        }
        if (a == "--json") {
            json = true;
        } else if (a == "--as-labelled") {
            mirror_ok = false;
        } else if (a == "--frames") {
            if (i + 1 >= argc) return silo::cli::usage_error(tool, "--frames needs A:B");
            const std::string r = argv[++i];
            const auto c = r.find(':');
            bool good = c != std::string::npos;
            if (good && c > 0) good = parse_long(r.substr(0, c), lo);
            if (good && c + 1 < r.size()) good = parse_long(r.substr(c + 1), hi);
            if (!good) return silo::cli::usage_error(tool, "--frames needs A:B, e.g. 0:100");
        } else if (!a.empty() && a[0] == '-') {
            return silo::cli::usage_error(tool, "unknown option '" + a + "'");
        } else {
            files.push_back(a);
        }
    }
    if (files.size() != 2) return silo::cli::usage_error(tool, "expected TRACKED.json and TRUTH.json");
    silo::io::points_file tracked, truth;
    if (const auto r = silo::io::read_points_json(files[0], tracked); !r) return silo::cli::fail(tool, r.description());
    if (const auto r = silo::io::read_points_json(files[1], truth); !r) return silo::cli::fail(tool, r.description());

    // Matched frames and the depth shift.
    std::vector<long> common;
    std::size_t only_tracked = 0, only_truth = 0;
    for (const auto& [idx, fp] : tracked.frames) {
        if (idx < lo || idx >= hi) continue;
        if (truth.frames.count(idx)) common.push_back(idx);
        else ++only_tracked;
    }
    for (const auto& [idx, fp] : truth.frames)
        if (idx >= lo && idx < hi && !tracked.frames.count(idx)) ++only_truth;
    if (common.empty()) return silo::cli::fail(tool, "no frame index appears in both files");
    std::size_t npts = truth.frames[common[0]].size();
    for (long idx : common) {
        if (tracked.frames[idx].size() != truth.frames[idx].size() || truth.frames[idx].size() != npts)
            return silo::cli::fail(tool, "frame " + std::to_string(idx) + ": the files have different point counts");
    }
    const auto& names = truth.names.size() == npts ? truth.names : tracked.names;

    // The kinetic jump of the whole clip (every point's left-right partner, depth reflected) casts
    // exactly the same silhouettes in a parallel view, so no silhouette tracker can tell it from
    // the truth.  It is scored too, and reported as "mirrored".
    std::vector<std::size_t> partner(npts);
    for (std::size_t k = 0; k < npts; ++k) {
        partner[k] = k;
        if (k >= names.size()) continue;
        std::string other = names[k];
        if (other.rfind("l_", 0) == 0) other[0] = 'r';
        else if (other.rfind("r_", 0) == 0) other[0] = 'l';
        for (std::size_t m = 0; m < names.size() && m < npts; ++m)
            if (names[m] == other) partner[k] = m;
    }
    struct scored {
        double depth_shift = 0;
        std::vector<std::array<double, 3>> sq;
        std::array<double, 3> all{0, 0, 0};
    };
    auto score = [&](bool mirrored) {
        scored r;
        auto tracked_point = [&](long idx, std::size_t k) {
            std::array<double, 3> p = tracked.frames[idx][mirrored ? partner[k] : k];
            if (mirrored) p[2] = -p[2];
            return p;
        };
        for (long idx : common)
            for (std::size_t k = 0; k < npts; ++k) r.depth_shift += truth.frames[idx][k][2] - tracked_point(idx, k)[2];
        r.depth_shift /= double(common.size() * npts);
        r.sq.assign(npts, {0, 0, 0});
        for (long idx : common)
            for (std::size_t k = 0; k < npts; ++k) {
                const auto p = tracked_point(idx, k);
                for (int a = 0; a < 3; ++a) {
                    const double d = p[std::size_t(a)] + (a == 2 ? r.depth_shift : 0) - truth.frames[idx][k][std::size_t(a)];
                    r.sq[k][std::size_t(a)] += d * d;
                }
            }
        for (std::size_t k = 0; k < npts; ++k)
            for (int a = 0; a < 3; ++a) r.all[std::size_t(a)] += r.sq[k][std::size_t(a)];
        return r;
    };
    const scored direct = score(false), mirror = score(true);
    const bool use_mirror = mirror_ok && mirror.all[0] + mirror.all[1] + mirror.all[2] < direct.all[0] + direct.all[1] + direct.all[2];
    const scored& best = use_mirror ? mirror : direct;
    const double depth_shift = best.depth_shift;
    const auto& sq = best.sq;
    const auto& all = best.all;
    const double nf = double(common.size());
    auto rms = [](double s, double n) { return std::sqrt(s / n); };

    if (json) {
        std::string o = "{\"frames\": " + std::to_string(common.size()) +
                        ", \"frames_only_in_tracked\": " + std::to_string(only_tracked) +
                        ", \"frames_only_in_truth\": " + std::to_string(only_truth) + ", \"depth_shift_px\": ";
        silo::cli::append_double(o, depth_shift, 8);
        auto triple = [&](const std::array<double, 3>& s3, double count) {
            o += "\"horizontal\": ";
            silo::cli::append_double(o, rms(s3[0], count), 6);
            o += ", \"vertical\": ";
            silo::cli::append_double(o, rms(s3[1], count), 6);
            o += ", \"line_of_sight\": ";
            silo::cli::append_double(o, rms(s3[2], count), 6);
        };
        o += std::string(", \"mirrored\": ") + (use_mirror ? "true" : "false");
        o += ",\n \"as_labelled\": {";
        triple(direct.all, nf * double(npts));
        o += "},\n \"overall\": {";
        triple(all, nf * double(npts));
        o += "},\n \"points\": [";
        for (std::size_t k = 0; k < npts; ++k) {
            o += k ? ",\n  {\"name\": " : "\n  {\"name\": ";
            silo::cli::append_json_string(o, k < names.size() ? names[k] : std::to_string(k));
            o += ", ";
            triple(sq[k], nf);
            o += "}";
        }
        o += "]}";
        std::printf("%s\n", o.c_str());
        return 0;
    }
    std::printf("RMS error in pixels over %zu frames (depth shifted by %.2f px to match the truth's mean)%s\n",
                common.size(), depth_shift,
                use_mirror ? ";\nscored as the clip's kinetic jump (left and right exchanged, depth reflected: the same silhouettes)" : "");
    if (only_tracked || only_truth)
        std::printf("(frames only in the tracked file: %zu, only in the truth: %zu; not scored)\n", only_tracked, only_truth);
    std::printf("%-12s %10s %10s %14s\n", "point", "horizontal", "vertical", "line of sight");
    for (std::size_t k = 0; k < npts; ++k)
        std::printf("%-12s %10.2f %10.2f %14.2f\n", k < names.size() ? names[k].c_str() : std::to_string(k).c_str(),
                    rms(sq[k][0], nf), rms(sq[k][1], nf), rms(sq[k][2], nf));
    if (use_mirror)
        std::printf("%-12s %10.2f %10.2f %14.2f\n", "as labelled", rms(direct.all[0], nf * double(npts)),
                    rms(direct.all[1], nf * double(npts)), rms(direct.all[2], nf * double(npts)));
    std::printf("%-12s %10.2f %10.2f %14.2f\n", "overall", rms(all[0], nf * double(npts)), rms(all[1], nf * double(npts)),
                rms(all[2], nf * double(npts)));
    return 0;
}
