// silo-mocap retarget-report, step 2: the report (markdown) and --clamps-csv from the
// evaluated trials (retarget_report.hpp): the round-trip errors, the clamps per parameter,
// the swing magnitudes, the glitches and which joint carries each landmark.
#include "retarget_report.hpp"

#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <utility>

namespace silo::cli {

namespace {

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string error_cell(const silo::io::roundtrip_error& e) {
    return fmt("%.2f", e.mean_cm) + " | " + fmt("%.2f", e.p99_cm) + " | " + fmt("%.2f", e.max_cm) + " (" +
           std::string(silo::point_names[silo::index(e.worst_point)]) + " @" + std::to_string(e.worst_frame) + ")";
}

// Nearest-rank percentile (q in [0, 1]) of a sorted vector.
double percentile(const std::vector<double>& sorted, double q) {
    if (sorted.empty()) return 0.0;
    const double rank = std::ceil(q * static_cast<double>(sorted.size()));
    const std::size_t i = rank < 1 ? 0 : static_cast<std::size_t>(rank) - 1;
    return sorted[std::min(i, sorted.size() - 1)];
}

std::string percentiles_cell(std::vector<double> v) {
    if (v.empty()) return "-";
    std::sort(v.begin(), v.end());
    return fmt("%.1f", percentile(v, 0.5)) + " / " + fmt("%.1f", percentile(v, 0.95)) + " / " + fmt("%.1f", v.back());
}

std::string range_cell(const silo::pose_parameter_info& info) {
    return fmt("%.0f", info.min * rad_to_deg) + ".." + fmt("%.0f", info.max * rad_to_deg);
}

// "676-678, 700, 702-705" from sorted frame numbers, at most `limit` runs.
std::string frame_runs(const std::vector<std::uint32_t>& frames, std::size_t limit) {
    std::string s;
    std::size_t runs = 0;
    for (std::size_t i = 0; i < frames.size();) {
        std::size_t j = i;
        while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
        if (runs < limit) {
            if (runs) s += ", ";
            s += std::to_string(frames[i]);
            if (j > i) s += "-" + std::to_string(frames[j]);
        }
        ++runs;
        i = j + 1;
    }
    if (runs > limit) s += ", ... (" + std::to_string(runs) + " runs)";
    return s;
}

// The clamp counts: one row per bounded angle, over every trial (standard dimensions).
std::string clamp_section(const std::vector<trial_result>& results, const std::vector<std::string>& inputs) {
    std::string md;
    md += "\n## Clamps per parameter\n\n"
          "Standard dimensions (the library's, as `silo-pack` retargets), every frame of every trial above. "
          "A parameter is clamped **at its bound** when its own value is outside its range (\"beyond\": by "
          "how much, degrees), or **by the swing limit** when, after that, the magnitude |w| of its "
          "2-parameter swing still exceeds `swing_limit` (pose_parameters.hpp), the margin that keeps the "
          "exp-map singularity (|w| = 180 deg) out of range: both components are then scaled down (\"|w| "
          "beyond\": |w| before clamping less the limit). A frame can count in both. Children are measured "
          "in their parent's clamped frame, so a clamped shoulder can also clamp the wrist. "
          "Percentiles are nearest-rank over the clamped frames outside data glitches. **Glitches** "
          "(`silo::io::find_landmark_glitches`): runs of frames entered and left by a jump of the "
          "landmarks no body makes (listed below the table); their clamps are counted apart.\n\n";
    md += "| # | parameter | range (deg) | swing limit (deg) | frames clamped | at the bound | beyond p50 / p95 / max | "
          "by the swing limit | \\|w\\| beyond p50 / p95 / max | in glitches | trials (frames clamped, outside glitches) |\n";
    md += "|---:|---|---|---:|---:|---:|---|---:|---|---:|---|\n";
    std::size_t total_frames = 0, total_clamped = 0, total_glitch = 0;
    for (const trial_result& t : results) {
        total_frames += t.frames;
        total_clamped += t.clamped_frames - t.clamped_glitch_frames;
        total_glitch += t.clamped_glitch_frames;
    }
    for (std::size_t i = 0; i < silo::pose_angle_count; ++i) {
        const silo::pose_parameter_info& info = silo::pose_parameter_table[i];
        if (info.kind == silo::joint_kind::circular) continue;
        std::size_t frames = 0, bound_frames = 0, swing_frames = 0, glitch_frames = 0;
        std::vector<double> beyond, swing_beyond;
        std::string trials;
        std::vector<std::pair<std::size_t, std::string>> per_trial;
        for (const trial_result& t : results) {
            std::vector<std::uint32_t> real, glitch;
            for (const clamp_event& e : t.clamps) {
                if (e.parameter != i) continue;
                std::vector<std::uint32_t>& into = t.in_glitch[e.frame] ? glitch : real;
                if (into.empty() || into.back() != e.frame) into.push_back(e.frame);
                if (t.in_glitch[e.frame]) continue;
                if (e.swing) {
                    ++swing_frames;
                    swing_beyond.push_back(e.excess_deg);
                } else {
                    ++bound_frames;
                    beyond.push_back(e.excess_deg);
                }
            }
            frames += real.size();
            glitch_frames += glitch.size();
            if (!real.empty()) per_trial.emplace_back(real.size(), t.name);
        }
        std::stable_sort(per_trial.begin(), per_trial.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
        for (std::size_t k = 0; k < per_trial.size(); ++k) {
            if (k == 4) {
                trials += ", ... (" + std::to_string(per_trial.size()) + " trials)";
                break;
            }
            if (k) trials += ", ";
            trials += per_trial[k].second + " " + std::to_string(per_trial[k].first);
        }
        const double limit = info.kind == silo::joint_kind::swing ? silo::swing_limit(info.part) : 0.0;
        md += "| " + std::to_string(i) + " | " + std::string(silo::pose_parameter_names[i]) + " | " + range_cell(info) +
              " | " + (limit > 0 ? fmt("%.0f", limit * rad_to_deg) : std::string("-")) + " | " + std::to_string(frames) +
              " | " + std::to_string(bound_frames) + " | " + percentiles_cell(beyond) + " | " +
              (limit > 0 ? std::to_string(swing_frames) : std::string("-")) + " | " + percentiles_cell(swing_beyond) +
              " | " + std::to_string(glitch_frames) + " | " + (trials.empty() ? "-" : trials) + " |\n";
    }
    md += "\nFrames with any parameter clamped, outside glitches: " + std::to_string(total_clamped) + " of " +
          std::to_string(total_frames) + " (" + std::to_string(total_glitch) + " more inside glitches)";
    // Per input folder, e.g. the library's own trials when data/mocap is one of the inputs.
    if (inputs.size() > 1) {
        for (const std::string& in : inputs) {
            std::size_t n = 0, c = 0, g = 0, trials = 0;
            for (const trial_result& t : results) {
                const bool here = t.input == in || std::find(t.also_in.begin(), t.also_in.end(), in) != t.also_in.end();
                if (!here) continue;
                ++trials;
                n += t.frames;
                c += t.clamped_frames - t.clamped_glitch_frames;
                g += t.clamped_glitch_frames;
            }
            md += "; trials in " + in + " (" + std::to_string(trials) + "): " + std::to_string(c) + " of " +
                  std::to_string(n) + " (+" + std::to_string(g) + " in glitches)";
        }
    }
    md += ".\n";

    // How close real motion comes to each swing's singularity.
    md += "\n### Swing magnitudes: how close real motion comes to the singularity\n\n"
          "|w| before clamping, every frame outside glitches; the singularity is at 180 deg, the clamp at the "
          "swing limit.\n\n| part | components | swing limit (deg) | p99 \\|w\\| | max \\|w\\| (trial @frame) | "
          "frames above the limit |\n|---|---|---:|---:|---|---:|\n";
    for (std::size_t i = 0; i < silo::pose_angle_count; ++i) {
        const std::size_t j = swing_partner(i);
        if (j <= i) continue;
        const silo::body_part bp = silo::pose_parameter_table[i].part;
        const std::size_t part = silo::index(bp);
        std::vector<double> all;
        double best = 0;
        std::string where = "-";
        for (const trial_result& t : results) {
            all.insert(all.end(), t.swing_values[part].begin(), t.swing_values[part].end());
            if (t.max_swing[part] > best) {
                best = t.max_swing[part];
                where = t.name + " @" + std::to_string(t.max_swing_frame[part]);
            }
        }
        std::sort(all.begin(), all.end());
        const double limit = silo::swing_limit(bp);
        const auto above = static_cast<std::size_t>(all.end() - std::upper_bound(all.begin(), all.end(), limit));
        md += "| " + std::string(silo::body_part_names[part]) + " | " + std::string(silo::pose_parameter_names[i]) + ", " +
              std::string(silo::pose_parameter_names[j]) + " | " + fmt("%.0f", limit * rad_to_deg) + " | " +
              fmt("%.1f", percentile(all, 0.99) * rad_to_deg) + " | " + fmt("%.1f", best * rad_to_deg) + " (" + where +
              ") | " + std::to_string(above) + " |\n";
    }

    md += "\n### Glitches found\n\n| trial | frames | frames clamped in them |\n|---|---|---:|\n";
    bool any = false;
    for (const trial_result& t : results) {
        if (t.glitches.empty()) continue;
        any = true;
        std::string spans;
        for (const silo::io::frame_span& g : t.glitches) {
            if (!spans.empty()) spans += ", ";
            spans += std::to_string(g.first) + (g.last > g.first ? "-" + std::to_string(g.last) : std::string());
        }
        md += "| " + t.name + " | " + spans + " | " + std::to_string(t.clamped_glitch_frames) + " |\n";
    }
    if (!any) md += "| (none) | | |\n";

    md += "\n### Where the clamps are (frames outside glitches)\n\n";
    for (std::size_t i = 0; i < silo::pose_angle_count; ++i) {
        std::string line;
        for (const trial_result& t : results) {
            std::vector<std::uint32_t> bound, swing;
            for (const clamp_event& e : t.clamps) {
                if (e.parameter != i || t.in_glitch[e.frame]) continue;
                std::vector<std::uint32_t>& into = e.swing ? swing : bound;
                if (into.empty() || into.back() != e.frame) into.push_back(e.frame);
            }
            if (bound.empty() && swing.empty()) continue;
            line += "  * " + t.name + ":";
            if (!bound.empty()) line += " at the bound " + frame_runs(bound, 8) + ";";
            if (!swing.empty()) line += " by the swing limit " + frame_runs(swing, 8) + ";";
            line.back() = '\n';
        }
        if (!line.empty()) md += "* " + std::string(silo::pose_parameter_names[i]) + "\n" + line;
    }
    return md;
}

std::string also_in_cell(const trial_result& t) {
    std::string s;
    for (const std::string& a : t.also_in) s += (s.empty() ? "" : ", ") + a;
    return s.empty() ? "-" : s;
}

} // namespace

std::string clamp_csv(const std::vector<trial_result>& results) {
    std::string csv = "trial,frame,parameter,cause,raw_deg,excess_deg,glitch\n";
    for (const trial_result& t : results)
        for (const clamp_event& e : t.clamps) {
            csv += t.name + "," + std::to_string(e.frame) + "," + std::string(silo::pose_parameter_names[e.parameter]) +
                   (e.swing ? ",swing_limit," : ",bound,") + fmt("%.3f", e.raw_deg) + "," + fmt("%.3f", e.excess_deg) +
                   (t.in_glitch[e.frame] ? ",1\n" : ",0\n");
        }
    return csv;
}

std::string retarget_report_markdown(const retarget_survey& survey, const std::vector<std::string>& inputs,
                                     const std::string& made_by) {
    const std::vector<trial_result>& results = survey.results;
    std::string md;
    md += "# Retargeting round trip on the shared CMU motion capture\n\n";
    md += "Made by:\n\n```\n" + made_by + "\n```\n\n";
    md += "Every frame of every trial is retargeted to the 38 pose parameters "
          "(`include/silo/body/retarget.hpp`), the pose is put through forward kinematics "
          "(`include/silo/body/body_model.hpp`), and the model's 20 points of interest are compared "
          "with the trial's landmarks (`formats/include/silo/io/mocap_landmarks.hpp`).\n\n"
          "Normalisation: both point sets have their pelvis at the origin (the pelvis error is 0 by "
          "construction and is left out); the landmarks are multiplied by a scale s (metres per file unit). "
          "Errors are 3-D distances in cm; mean and 99th percentile over all frames x 19 points, and the "
          "maximum with the point and frame where it occurs (frames count from 0).\n\n"
          "* **fitted**: the model's segment lengths and torso template fitted to the trial "
          "(`silo::io::fit_body_dimensions`, medians over the trial); s = the format's `meters_per_unit` "
          "(ASF `:units`), or, for BVH, which does not say (marked `*`), the ratio of the standard model's "
          "kinematic height (legs + mid-hip to neck + neck to top of head) to the figure's median one. "
          "This measures the angle representation; what remains is the rigid torso (a captured spine "
          "bends, the model's torso does not), clamping into the range of motion, and glitches in the data.\n"
          "* **standard**: the standard 1.75 m body (`silo::standard_body_dimensions`), the library's; "
          "s = the kinematic-height ratio, so the figure is as tall as the model. This adds the difference "
          "between the trial's proportions and the standard ones.\n\n";
    md += "| trial | family | frames | m/unit | fitted: mean | p99 | max cm (point @frame) | standard: mean | p99 | "
          "max cm (point @frame) | frames clamped (in glitches) | left check | also in |\n";
    md += "|---|---|---:|---:|---:|---:|---|---:|---:|---|---:|---:|---|\n";
    double sum_fitted = 0, sum_standard = 0;
    std::size_t sum_frames = 0;
    for (const trial_result& t : results) {
        md += "| " + t.name + " | " + t.family + " | " + std::to_string(t.frames) + " | " +
              fmt("%.4f", t.units.meters_per_unit) + (t.units.estimated ? "*" : "") + " | " + error_cell(t.fitted) +
              " | " + error_cell(t.standard) + " | " + std::to_string(t.clamped_frames) +
              (t.clamped_glitch_frames ? " (" + std::to_string(t.clamped_glitch_frames) + ")" : std::string()) + " | " +
              fmt("%.2f", t.left_is_left) + " | " + also_in_cell(t) + " |\n";
        sum_fitted += t.fitted.mean_cm * static_cast<double>(t.frames);
        sum_standard += t.standard.mean_cm * static_cast<double>(t.frames);
        sum_frames += t.frames;
    }
    if (sum_frames > 0) {
        md += "\nAll " + std::to_string(results.size()) + " trials, " + std::to_string(sum_frames) +
              " frames: mean " + fmt("%.2f", sum_fitted / static_cast<double>(sum_frames)) + " cm fitted, " +
              fmt("%.2f", sum_standard / static_cast<double>(sum_frames)) + " cm standard.\n";
    }
    md += "\n\"frames clamped\": frames in which at least one parameter was outside its range and was "
          "clamped (standard dimensions); in brackets, how many of them lie in data glitches (see "
          "the clamp counts below). \"left check\": mean cosine between the skeleton's left-right "
          "axis and the performer's left (up x forward, forward from the feet); 1 = left is the "
          "performer's left, negative = mirrored. \"also in\": other inputs with a byte-identical copy "
          "of the file (evaluated once).\n";
    md += clamp_section(results, inputs);

    md += "\n## Which joint carries each landmark\n\nOne trial per family (the first one found); "
          "\"rigid on J\" is a point that moves with joint J, placed from the rest pose.\n\n";
    md += "| landmark |";
    std::string sep = "|---|";
    for (const auto& [family, map] : survey.family_maps) {
        md += " " + family + " (" + survey.family_example.at(family) + ") |";
        sep += "---|";
    }
    md += "\n" + sep + "\n";
    auto row = [&](std::string_view label, auto&& get) {
        md += "| " + std::string(label) + " |";
        for (const auto& [family, map] : survey.family_maps) md += " " + get(map) + " |";
        md += "\n";
    };
    for (std::size_t i = 0; i < silo::point_count; ++i)
        row(silo::point_names[i], [i](const silo::io::mocap_landmark_map& m) { return m.points[i].description; });
    row("(skull)", [](const silo::io::mocap_landmark_map& m) { return m.has_skull ? m.skull.description : "-"; });
    row("(face)", [](const silo::io::mocap_landmark_map& m) { return m.has_face ? m.face.description : "-"; });
    row("(l thumb)", [](const silo::io::mocap_landmark_map& m) { return m.has_thumb[0] ? m.thumb[0].description : "-"; });
    row("(r thumb)", [](const silo::io::mocap_landmark_map& m) { return m.has_thumb[1] ? m.thumb[1].description : "-"; });

    if (!survey.failures.empty()) {
        md += "\n## Files that could not be retargeted\n\n";
        for (const std::string& f : survey.failures) md += "* " + f + "\n";
    }
    return md;
}

} // namespace silo::cli
