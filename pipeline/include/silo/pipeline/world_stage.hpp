// silo/pipeline/world_stage.hpp - the pipeline's stage in the world: the tracked clip placed on the
// floor in metres, its foot contacts and skate, the skate removed, the gait figures; the
// report.json fields and the --summary table of them.
//
//   world_stage(...) -> world_stage_result: the animated frames (first to last tracked) as poses and
//   pelvis positions for track.glb / track.bvh, trajectory.csv rows, per-frame flags, and figures.
//
// The work is in the core headers silo/track/world_placement.hpp (scale, ground line, elevation,
// held frames), foot_contacts.hpp (contacts, skate), foot_lock.hpp (skate removal) and
// gait_summary.hpp (speed, stride, cadence); this only runs them in order and formats the result.
// Allocates (the pipeline layer: once per clip).
#pragma once

#include "silo/io/text_output.hpp"

#include "silo/body/body_dimensions.hpp"
#include "silo/body/body_model.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/io/track_export.hpp"
#include "silo/track/foot_contacts.hpp"
#include "silo/track/foot_lock.hpp"
#include "silo/track/gait_summary.hpp"
#include "silo/track/world_placement.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace silo::pipeline {

struct world_stage_options {
    silo::world_placement_options placement;
    silo::foot_lock_options lock;
    bool lock_feet = true;
    double floor_tolerance = 0.03; ///< metres: "on the floor" in the figures below
};

struct world_stage_result {
    silo::world_clip clip;
    silo::body_dimensions body;             ///< the world figure (the tracked body scaled to the stature)
    std::vector<silo::pose_vector> poses;   ///< animated frames only: first..last (feet locked)
    std::vector<Eigen::Vector3d> roots;     ///< their pelvis positions (metres)
    std::vector<std::uint8_t> flags;        ///< every input frame: world_animated | world_whole | world_held
    std::vector<silo::contact_flags> contacts; ///< every input frame
    std::vector<double> lowest;             ///< every input frame: lowest sole height (metres; animated only)
    std::vector<silo::foot_contact> contacts_before, contacts_after; ///< skate before and after locking
    silo::foot_lock_report lock;
    silo::gait_summary gait;
    std::vector<silo::io::trajectory_row> trajectory;
    double skate_median_before = 0, skate_median_after = 0; ///< metres per contact
    double floor_fraction = 0;          ///< tracked animated frames whose lowest sole is within tolerance of the floor
    double floor_fraction_contact = 0;  ///< ... of the frames with a foot in contact
    double lock_rms_px = 0, lock_max_px = 0; ///< how far locking moved the 20 points, in image pixels
};

inline double median_value(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

/// poses: every input frame (skipped ones filled); tracked / cut: per frame; bottoms: the observed
/// silhouette's lowest point per frame (image pixels; NaN where none).
inline bool world_stage(const silo::body_dimensions& body, const std::vector<silo::pose_vector>& poses,
                        const std::vector<std::uint8_t>& tracked, const std::vector<std::uint8_t>& cut,
                        const std::vector<Eigen::Vector2d>& bottoms,
                        const std::vector<std::size_t>& frame_index, double fps, const world_stage_options& o,
                        world_stage_result& r, std::string& error) {
    const std::size_t n = poses.size();
    std::vector<double> scratch(silo::world_scratch_size(n));
    std::vector<Eigen::Vector3d> roots(n);
    std::vector<silo::frame_soles> soles(n);
    r.flags.assign(n, 0);
    r.contacts.assign(n, 0);
    const silo::world_status st = silo::place_in_world(body, poses, tracked, cut, bottoms, fps, o.placement, scratch, roots, r.flags,
                                                       r.contacts, soles, r.clip);
    if (st != silo::world_status::ok) {
        error = std::string("cannot place the track in the world: ") + silo::to_string(st);
        return false;
    }
    r.body = silo::scaled_body(body, r.clip.metres_per_model);
    std::vector<silo::foot_contact> list(n);
    auto contacts_of = [&](std::vector<silo::foot_contact>& out) {
        const std::size_t c = silo::list_foot_contacts(soles, r.contacts, list);
        out.assign(list.begin(), list.begin() + std::ptrdiff_t(std::min(c, list.size())));
    };
    contacts_of(r.contacts_before);
    std::vector<silo::pose_vector> locked = poses;
    if (o.lock_feet) {
        std::vector<Eigen::Vector3d> delta(3 * n);
        r.lock = silo::lock_feet(r.body, locked, roots, r.flags, r.contacts, soles, delta, o.lock);
    }
    contacts_of(r.contacts_after);
    auto skate = [](const std::vector<silo::foot_contact>& c) {
        std::vector<double> v;
        for (const auto& x : c) v.push_back(x.skate);
        return median_value(v);
    };
    r.skate_median_before = skate(r.contacts_before);
    r.skate_median_after = skate(r.contacts_after);
    r.lock_rms_px = r.lock.rms_point_shift * r.clip.pixels_per_metre;
    r.lock_max_px = r.lock.max_point_shift * r.clip.pixels_per_metre;
    r.gait = silo::summarise_gait(roots, r.flags, r.contacts_after, fps, scratch);
    r.lowest.assign(n, 0.0);
    std::size_t tracked_n = 0, on = 0, contact_n = 0, contact_on = 0;
    for (std::size_t f = 0; f < n; ++f) {
        if (!(r.flags[f] & silo::world_animated)) continue;
        r.lowest[f] = soles[f].lowest_y();
        const bool ok = std::abs(r.lowest[f]) <= o.floor_tolerance;
        if (tracked[f]) {
            ++tracked_n;
            on += ok;
        }
        if (r.contacts[f]) {
            double low = 1e300;
            for (int s = 0; s < 2; ++s)
                if (r.contacts[f] & (1u << s)) low = std::min(low, soles[f].foot[s].lowest().y());
            ++contact_n;
            contact_on += std::abs(low) <= o.floor_tolerance;
        }
    }
    r.floor_fraction = tracked_n ? double(on) / double(tracked_n) : 0;
    r.floor_fraction_contact = contact_n ? double(contact_on) / double(contact_n) : 0;
    // The animated frames and the trajectory.
    r.poses.assign(locked.begin() + std::ptrdiff_t(r.clip.first), locked.begin() + std::ptrdiff_t(r.clip.last + 1));
    r.roots.assign(roots.begin() + std::ptrdiff_t(r.clip.first), roots.begin() + std::ptrdiff_t(r.clip.last + 1));
    r.trajectory.clear();
    double prev_heading = 0;
    for (std::size_t f = r.clip.first; f <= r.clip.last; ++f) {
        silo::io::trajectory_row row;
        row.frame = f < frame_index.size() ? frame_index[f] : f;
        row.time = double(f - r.clip.first) / fps;
        row.x = roots[f].x();
        row.z = roots[f].z();
        const Eigen::Vector3d face = silo::local_rotation(silo::body_part::torso, locked[f], r.body) * Eigen::Vector3d::UnitZ();
        double h = std::atan2(face.x(), face.z()) * 180.0 / std::numbers::pi;
        if (f > r.clip.first) h = prev_heading + std::remainder(h - prev_heading, 360.0);
        prev_heading = h;
        row.heading = h;
        const std::size_t a = f > r.clip.first ? f - 1 : f, b = f < r.clip.last ? f + 1 : f;
        row.speed = b > a ? std::hypot(roots[b].x() - roots[a].x(), roots[b].z() - roots[a].z()) * fps / double(b - a) : 0;
        r.trajectory.push_back(row);
    }
    return true;
}

/// The report.json object "world": {...} (no leading comma).
inline std::string world_report_json(const world_stage_result& r, const world_stage_options& o) {
    auto num = [](std::string& s, double v, int digits = 6) { io::append_double(s, std::isfinite(v) ? v : 0.0, digits); };
    std::string s = "\"world\": {\"first_frame\": " + std::to_string(r.clip.first) +
                    ", \"last_frame\": " + std::to_string(r.clip.last) +
                    ", \"animated_frames\": " + std::to_string(r.clip.last - r.clip.first + 1) +
                    ", \"whole_frames\": " + std::to_string(r.clip.whole_frames) + ", \"stature_m\": ";
    num(s, r.body.stature);
    s += ", \"metres_per_model_metre\": ";
    num(s, r.clip.metres_per_model);
    s += ", \"model_scale_px\": ";
    num(s, r.clip.model_scale);
    s += ", \"pixels_per_metre\": ";
    num(s, r.clip.pixels_per_metre);
    s += ", \"elevation_deg\": ";
    num(s, r.clip.elevation * 180.0 / std::numbers::pi);
    s += std::string(", \"elevation_from\": \"") + silo::to_string(r.clip.elevation_from) + "\", \"ground_line\": [";
    num(s, r.clip.ground_a);
    s += ", ";
    num(s, r.clip.ground_b, 8);
    s += "], \"ground_points\": " + std::to_string(r.clip.ground_points) + ", \"ground_rms_px\": ";
    num(s, r.clip.ground_rms);
    s += ",\n  \"contacts\": " + std::to_string(r.contacts_after.size()) + ", \"skate_cm_median_before\": ";
    num(s, 100 * r.skate_median_before);
    s += ", \"skate_cm_median\": ";
    num(s, 100 * r.skate_median_after);
    s += std::string(", \"feet_locked\": ") + (o.lock_feet ? "true" : "false") + ", \"lock_shift_px_rms\": ";
    num(s, r.lock_rms_px);
    s += ", \"lock_shift_px_max\": ";
    num(s, r.lock_max_px);
    s += ", \"lock_lift_m_max\": ";
    num(s, r.lock.max_lift);
    s += ", \"floor_tolerance_m\": ";
    num(s, o.floor_tolerance);
    s += ", \"on_floor_fraction\": ";
    num(s, r.floor_fraction);
    s += ", \"on_floor_fraction_contact\": ";
    num(s, r.floor_fraction_contact);
    s += ",\n  \"skate_cm_per_contact\": [";
    for (std::size_t i = 0; i < r.contacts_after.size(); ++i) {
        const auto& c = r.contacts_after[i];
        s += i ? ", {" : "{";
        s += std::string("\"foot\": \"") + (c.foot == 0 ? "left" : "right") + "\", \"first\": " + std::to_string(c.first) +
             ", \"last\": " + std::to_string(c.last) + ", \"skate_cm\": ";
        num(s, 100 * c.skate, 4);
        s += ", \"before_cm\": ";
        num(s, i < r.contacts_before.size() ? 100 * r.contacts_before[i].skate : 0.0, 4);
        s += "}";
    }
    s += "]},\n \"gait\": {\"walk\": ";
    s += r.gait.is_walk ? "true" : "false";
    s += ", \"speed_m_s\": ";
    num(s, r.gait.speed);
    s += ", \"distance_m\": ";
    num(s, r.gait.distance);
    s += ", \"stride_m\": ";
    num(s, r.gait.stride_length);
    s += ", \"cadence_steps_min\": ";
    num(s, r.gait.cadence);
    s += ", \"strides\": " + std::to_string(r.gait.strides) + "}";
    return s;
}

/// Fitted-vs-observed IoU, summed apart over the tracked frames and over those of them clear of the
/// image's edge and those at it; "all frames" is the tracked sum over every frame (untracked as 0).
struct iou_summary {
    struct part {
        double sum = 0;
        std::size_t frames = 0;
        double mean() const { return frames ? sum / double(frames) : 0.0; }
    };
    part tracked, clear_of_edge, at_edge;
    std::size_t all_frames = 0;
    void add(double iou, bool is_tracked, bool at_border) {
        ++all_frames;
        if (!is_tracked) return;
        tracked.sum += iou;
        ++tracked.frames;
        part& p = at_border ? at_edge : clear_of_edge;
        p.sum += iou;
        ++p.frames;
    }
    std::string json() const {
        std::string s = "{";
        const part all{tracked.sum, all_frames};
        const std::pair<const char*, const part*> parts[] = {
            {"tracked", &tracked}, {"clear_of_edge", &clear_of_edge}, {"at_edge", &at_edge}, {"all_frames", &all}};
        for (const auto& [k, p] : parts) {
            s += std::string(s.size() > 1 ? ", \"" : "\"") + k + "\": {\"mean\": ";
            io::append_double(s, p->mean(), 6);
            s += ", \"frames\": " + std::to_string(p->frames) + "}";
        }
        return s + "}";
    }
};

/// The --summary table (stdout).
inline std::string world_summary_table(const std::string& name, std::size_t frames, std::size_t tracked, const iou_summary& iou,
                                       const world_stage_result& r) {
    char buf[1024];
    std::string s;
    auto line = [&](const char* k, const std::string& v) {
        std::snprintf(buf, sizeof buf, "  %-22s %s\n", k, v.c_str());
        s += buf;
    };
    auto fmt = [&](const char* f, double v) {
        std::snprintf(buf, sizeof buf, f, v);
        return std::string(buf);
    };
    s += name + "\n";
    line("frames tracked", std::to_string(tracked) + " of " + std::to_string(frames) + " (animated " +
                               std::to_string(r.clip.first) + "-" + std::to_string(r.clip.last) + ")");
    // Over the tracked frames, and apart where the silhouette is cut by the image's edge (WHY: a mean
    // over every frame counted the empty ones as 0 and read as a bad fit).
    line("mean IoU", fmt("%.3f", iou.tracked.mean()) + " over " + std::to_string(iou.tracked.frames) + " tracked frames (" +
                         fmt("%.3f", iou.clear_of_edge.mean()) + " over " + std::to_string(iou.clear_of_edge.frames) +
                         " clear of the image's edge, " + fmt("%.3f", iou.at_edge.mean()) + " over " +
                         std::to_string(iou.at_edge.frames) + " at it)");
    line("scale", fmt("%.1f px/m", r.clip.pixels_per_metre) + fmt(", stature %.2f m", r.body.stature) +
                      fmt(", elevation %.1f deg", r.clip.elevation * 180.0 / std::numbers::pi) + " (" +
                      silo::to_string(r.clip.elevation_from) + ")");
    line("feet on the floor", fmt("%.0f%% of tracked frames", 100 * r.floor_fraction) + fmt(" (within %.0f cm)", 3.0));
    line("foot skate", fmt("%.1f cm per contact (median; ", 100 * r.skate_median_after) +
                           fmt("%.1f before locking), ", 100 * r.skate_median_before) +
                           std::to_string(r.contacts_after.size()) + " contacts");
    if (r.gait.is_walk) {
        line("speed", fmt("%.2f m/s", r.gait.speed));
        line("stride length", fmt("%.2f m", r.gait.stride_length));
        line("cadence", fmt("%.0f steps/min", r.gait.cadence));
    } else {
        line("speed", fmt("%.2f m/s (not a walk: no stride or cadence)", r.gait.speed));
    }
    return s;
}

} // namespace silo::pipeline
