// silo-mocap retarget / retarget-report: motions as body-model poses (paper §2.2).
//
//   silo-mocap retarget FILE [--asf SKEL.asf] [--fit] -o OUT.csv
//       one row per frame: frame, then the 38 pose parameters in index order
//       (angles in radians; image_tx, image_ty = 0 and image_scale = 1, the
//       standard placement).  --fit: on body dimensions fitted to the file's
//       skeleton instead of the standard 1.75 m figure.
//   silo-mocap retarget-report MOCAP... [--glitch TRIAL[:FIRST-LAST]]... -o REPORT.md
//                              [--clamps-csv CLAMPS.csv]
//       for every BVH and AMC file under MOCAP (files or folders; byte-identical
//       copies are evaluated once): the joint that carries each landmark, the
//       round-trip error of the retargeting with fitted and with standard body
//       dimensions (silo/io/motion_retarget.hpp says exactly how it is measured),
//       and the clamp counts per parameter (frames, how far beyond the bound,
//       bound or swing-magnitude limit, data glitches apart: those the jump
//       detector finds and those named by --glitch, TRIAL as the report names it);
//       --clamps-csv: one row per clamped parameter and frame.
// main.cpp dispatches argv[1] == "retarget" / "retarget-report" here, with argv
// unchanged (argv[1] is the command name); declared in retarget_command.hpp.  The
// report itself is retarget_report.hpp's.
#include "retarget_command.hpp"
#include "retarget_report.hpp"

#include "common/cli.hpp"
#include "common/cli_options.hpp"

#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion.hpp"
#include "silo/io/motion_retarget.hpp"

#include "silo/body/body_dimensions.hpp"
#include "silo/body/pose_parameters.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace {

constexpr const char* tool = "silo-mocap";

} // namespace

int run_retarget(int argc, char** argv) {
    std::string file, asf, out;
    bool fit = false;
    silo::cli::tool_app app;
    silo::cli::add_string(app, "--asf", asf);
    silo::cli::add_string(app, "-o,--output", out);
    silo::cli::add_flag(app, "--fit", fit);
    std::vector<std::string> files;
    // argv[1] is the command, read by main.cpp.
    if (auto rc = silo::cli::parse(app, tool, argc - 1, argv + 1, print_help, &files)) return *rc;
    if (files.size() > 1)
        return silo::cli::usage_error(tool, "more than one input file ('" + files[0] + "' and '" + files[1] + "')");
    if (!files.empty()) file = files[0];
    if (file.empty()) return silo::cli::usage_error(tool, "retarget: missing input FILE");
    if (out.empty()) return silo::cli::usage_error(tool, "retarget: missing -o OUT.csv");

    silo::io::motion m;
    silo::io::mocap_file_options o;
    o.asf_path = asf;
    if (const silo::io::parse_result r = silo::io::read_mocap_file(file, m, o); !r)
        return silo::cli::fail(tool, r.description());
    silo::io::mocap_landmark_map map;
    std::string error;
    if (!silo::io::map_landmarks(m, map, error))
        return silo::cli::fail(tool, error, "the landmark names each family uses are listed in docs/body-model.md");
    std::vector<silo::landmark_set> frames;
    silo::io::motion_landmarks(m, map, frames);
    const silo::io::unit_scale units = silo::io::motion_unit_scale(m, frames);
    const silo::body_dimensions dims =
        fit ? silo::io::fit_body_dimensions(frames, units.meters_per_unit) : silo::standard_body_dimensions();
    std::vector<silo::pose_vector> poses;
    std::vector<silo::retarget_report> reports;
    silo::io::retarget_frames(dims, frames, poses, &reports);

    std::string csv = "frame";
    for (std::string_view n : silo::pose_parameter_names) {
        csv += ',';
        csv += n;
    }
    csv += '\n';
    std::size_t clamped_frames = 0;
    for (std::size_t f = 0; f < poses.size(); ++f) {
        csv += std::to_string(f);
        for (int i = 0; i < static_cast<int>(silo::pose_parameter_count); ++i) {
            csv += ',';
            silo::cli::append_double(csv, poses[f][i]);
        }
        csv += '\n';
        clamped_frames += reports[f].clamped != 0 ? 1 : 0;
    }
    if (!silo::cli::write_file_atomic(out, csv, error)) return silo::cli::fail(tool, error);
    std::fprintf(stderr, "%s: %zu frames -> %s (%s dimensions; %zu frames had a parameter clamped into its range)\n",
                 tool, poses.size(), out.c_str(), fit ? "fitted" : "standard", clamped_frames);
    return 0;
}

int run_retarget_report(int argc, char** argv) {
    std::vector<std::string> inputs;
    std::string out, csv_out;
    std::vector<silo::cli::named_glitch> named;
    std::string glitch_args; // as given, for the "Made by" line
    silo::cli::tool_app app;
    silo::cli::add_string(app, "-o,--output", out);
    silo::cli::add_string(app, "--clamps-csv", csv_out);
    silo::cli::add_value(app, "--glitch", [&](const std::string& v) {
        silo::cli::named_glitch g;
        if (!silo::cli::parse_glitch(v, g))
            throw silo::cli::usage_failure("--glitch '" + v + "': expected TRIAL or TRIAL:FIRST-LAST, e.g. "
                                           "asf-amc/60/60_10.amc:294-316");
        named.push_back(g);
        glitch_args += " --glitch " + v;
    });
    if (auto rc = silo::cli::parse(app, tool, argc - 1, argv + 1, print_help, &inputs)) return *rc;
    if (inputs.empty()) return silo::cli::usage_error(tool, "retarget-report: missing MOCAP files or folders");
    if (out.empty()) return silo::cli::usage_error(tool, "retarget-report: missing -o REPORT.md");

    const silo::cli::retarget_survey survey = silo::cli::survey_trials(inputs, named);
    const std::vector<silo::cli::trial_result>& results = survey.results;
    for (const silo::cli::named_glitch& g : named) {
        bool found = false;
        for (const silo::cli::trial_result& t : results) found = found || t.name == g.trial;
        if (!found)
            std::fprintf(stderr, "%s: warning: --glitch names '%s', which is no trial of the report\n", tool,
                         g.trial.c_str());
    }

    std::string made_by = "silo-mocap retarget-report";
    for (const std::string& in : inputs) made_by += " " + in;
    made_by += glitch_args + " -o " + out + (csv_out.empty() ? std::string() : " --clamps-csv " + csv_out);
    const std::string md = silo::cli::retarget_report_markdown(survey, inputs, made_by);
    std::string error;
    if (!silo::cli::write_file_atomic(out, md, error)) return silo::cli::fail(tool, error);
    if (!csv_out.empty() && !silo::cli::write_file_atomic(csv_out, silo::cli::clamp_csv(results), error))
        return silo::cli::fail(tool, error);
    std::fprintf(stderr, "%s: %zu trials -> %s%s\n", tool, results.size(), out.c_str(),
                 survey.failures.empty() ? "" : " (some files failed: see the report)");
    return survey.failures.empty() ? 0 : 1;
}
