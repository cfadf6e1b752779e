// silo-bench: throughput of every pipeline stage on one core, beside the
// machine's memory bandwidth and, where present, OpenCV's figures for the same
// inputs (issue 8).  Text by default, --json for a machine-readable report.
//
//   silo-bench [--library LIB.silo] [--data DIR] [--stage NAME[,NAME]] [--quick] [--json]
//
// Adding a stage: write a function
//   void stage_NAME(context& c, stage_report& r)
// that fills r.metrics (and r.table if it has one), in the stages_*.cpp of
// its kind (declared in bench.hpp), and point its row of stage_table() at
// it; a row without a function shows as "missing" in every report.
//
// Files: bench.hpp (what they share), stages_image.cpp, stages_scan.cpp,
// stages_lookup.cpp, stages_track.cpp (the stages), peers.cpp (OpenCV's
// figures), report.cpp (text and JSON), main.cpp (options, the stage table).
#include "bench.hpp"

#include "common/cli.hpp"
#include "common/cli_options.hpp"

#include "silo/library/silo_file.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

#include <sys/resource.h>

using namespace silo::bench;

namespace {

constexpr const char* tool = "silo-bench";

// --- the stage table: the extension point ------------------------------------------------

const std::vector<stage_def>& stage_table() {
    static const std::vector<stage_def> t = {
        {"bandwidth", "sequential memory read (the hardware limit of the scan)", stage_bandwidth},
        {"segment", "background subtraction + graph cut + components, 320 x 240", stage_segment},
        {"distance", "exact Euclidean distance transform, 320 x 240", stage_distance},
        {"describe", "contour + turning angle + border points (describe_silhouette)", stage_describe},
        {"scan", "lookup scan kernels over 10^4..10^6 library views", stage_scan},
        {"viterbi", "Viterbi step, K = 100 candidates", stage_viterbi},
        {"smooth", "spline smoothing of the chosen poses", stage_smooth},
        {"restricted", "restricted search on a rendered walk: views examined, recall of the linear top 50", stage_restricted},
        {"lookup", "rank fusion: bounded memory vs 4 bytes a view, default library and 10x", stage_lookup},
        {"track", "end-to-end tracking frames/s, 320 x 240, refinement off", stage_track},
        {"refine", "end-to-end tracking frames/s with refinement (600 evaluations a block)", stage_refine},
        {"threads", "batch tracking with the lookups on 1 and 2 threads", stage_threads},
    };
    return t;
}

void print_help() {
    std::printf(
        "silo-bench - throughput of every silo stage on one core, beside the memory bandwidth and OpenCV\n\n"
        "Usage:\n"
        "  silo-bench [options]\n\n"
        "Options:\n"
        "  --library LIB.silo   library whose VIEW records the scan replicates to 10^4, 10^5, 10^6 views\n"
        "                       (default: random views); e.g. silo-pack data/mocap -o default.silo\n"
        "  --data DIR           CDnet-style clip for the segmentation stage (a folder with frames/, or any\n"
        "                       silo-segment INPUT of at least 320 x 240; centre-cropped to 320 x 240).\n"
        "                       Default: $SILO_BENCH_DATA, $SILO_SHARED_DIR/data/video/cdnet-pedestrians,\n"
        "                       ../shared/data/video/cdnet-pedestrians; synthetic moving blobs if none\n"
        "  --stage NAME[,NAME]  only these stages (repeatable); --list shows them\n"
        "  --quick              small inputs and few repetitions (seconds, for smoke tests)\n"
        "  --max-views N        largest scan size (default 1000000)\n"
        "  --json               one JSON object on stdout instead of text\n"
        "  --python CMD         interpreter for bench/opencv_peers.py (default: $SILO_PYTHON, else python3,\n"
        "                       then Debian's /usr/bin/python3)\n"
        "  --no-peers           do not run the OpenCV peers\n"
        "  --list               list the stages and exit\n"
        "  -h, --help           this text\n\n"
        "Example (from the repository root):\n"
        "  build/tools/silo-pack data/mocap -o default.silo\n"
        "  build/tools/silo-bench --library default.silo --json > bench.json\n");
}

/// @return nothing to go on, or the exit code (the help or a usage error printed)
std::optional<int> parse_args(int argc, char** argv, options& o, bool& list) {
    namespace cl = silo::cli;
    cl::tool_app app;
    cl::add_string(app, "--library", o.library, "--library needs a file");
    cl::add_string(app, "--data", o.data, "--data needs a folder");
    cl::add_string(app, "--python", o.python, "--python needs a command");
    cl::add_value(
        app, "--stage",
        [&o](const std::string& v) {
            std::size_t at = 0;
            while (at <= v.size()) {
                const std::size_t comma = std::min(v.find(',', at), v.size());
                const std::string name = v.substr(at, comma - at);
                const auto& t = stage_table();
                if (std::none_of(t.begin(), t.end(), [&](const stage_def& d) { return name == d.name; }))
                    throw cl::usage_failure("unknown stage '" + name + "' (--list shows them)");
                o.stages.push_back(name);
                at = comma + 1;
            }
        },
        "--stage needs a name");
    cl::add_value(
        app, "--max-views",
        [&o](const std::string& v) {
            char* end = nullptr;
            const long long n = std::strtoll(v.c_str(), &end, 10);
            if (!end || *end || n < 1 || n > 100000000) throw cl::usage_failure("--max-views: '" + v + "' is not 1..10^8");
            o.max_views = static_cast<std::size_t>(n);
        },
        "--max-views needs a count");
    cl::add_flag(app, "--quick", o.quick);
    cl::add_flag(app, "--json", o.json);
    cl::add_flag(app, "--no-peers", o.no_peers);
    cl::add_flag(app, "--list", list);
    return cl::parse(app, tool, argc, argv, print_help, nullptr, "unknown argument");
}

} // namespace

int main(int argc, char** argv) {
    context c;
    bool list = false;
    if (auto rc = parse_args(argc, argv, c.opt, list)) return *rc;
    if (list) {
        for (const stage_def& d : stage_table()) std::printf("%-10s %s%s\n", d.name, d.what, d.run ? "" : " (not written yet)");
        return 0;
    }
    if (!c.opt.library.empty()) {
        std::string err;
        if (!c.library_file.open(c.opt.library, err)) return silo::cli::fail(tool, err);
        silo::silo_file_view file;
        if (const silo::silo_file_error e = silo::silo_file_view::open(c.library_file.data(), c.library_file.size(), file))
            return silo::cli::fail(tool, silo::io::describe(e, c.opt.library));
        if (const silo::library_error e = silo::pose_library_view::open(file, c.library))
            return silo::cli::fail(tool, silo::io::describe(e, c.opt.library));
    }
    run_output o;
    double loads[1] = {0};
    if (::getloadavg(loads, 1) == 1) o.load = loads[0];
    auto selected = [&](const char* name) {
        return c.opt.stages.empty() || std::find(c.opt.stages.begin(), c.opt.stages.end(), name) != c.opt.stages.end();
    };
    for (const stage_def& d : stage_table()) {
        if (!selected(d.name)) continue;
        stage_report r;
        if (d.run) {
            d.run(c, r);
        } else {
            r.status = "missing";
            r.note = "not written yet: add stage_" + std::string(d.name) + " to stage_table() in tools/silo-bench/main.cpp";
        }
        o.stages.emplace_back(&d, std::move(r));
    }
    // Peers, attached to our figures for the same inputs.
    stage_report* seg = nullptr;
    stage_report* dist = nullptr;
    for (auto& [d, r] : o.stages) {
        if (!std::strcmp(d->name, "segment") && r.status == "ok") seg = &r;
        if (!std::strcmp(d->name, "distance") && r.status == "ok") dist = &r;
    }
    if ((seg || dist) && !c.opt.no_peers) {
        ensure_frames(c);
        ensure_dt_mask(c);
        const peers_result p = run_peers(c);
        for (stage_report* r : {seg, dist}) {
            if (!r) continue;
            r->note += "; " + p.note;
            if (!p.ok) continue;
            if (r == seg) {
                r->add("opencv_mog2_fps", p.mog2_fps, "frames/s");
                r->add("fps_over_mog2", r->find("fps")->value / p.mog2_fps, "");
                r->add("online_fps_over_mog2", r->find("online_fps")->value / p.mog2_fps, "");
            } else {
                r->add("opencv_transforms_per_s", p.dt_per_s, "1/s");
                r->add("opencv_mask5_transforms_per_s", p.dt5_per_s, "1/s");
                r->add("speed_over_opencv", r->find("transforms_per_s")->value / p.dt_per_s, "");
            }
        }
    }
    rusage ru{};
    ::getrusage(RUSAGE_SELF, &ru);
    o.peak_rss = static_cast<double>(ru.ru_maxrss) * 1024.0;
    if (c.opt.json) print_json(c, o);
    else print_text(c, o);
    for (const auto& [d, r] : o.stages)
        if (r.status == "failed") return 1;
    return 0;
}
