// silo/pipeline/clip_outputs.hpp - what a tracked clip (clip_track) becomes: its agreement with
// the masks (IoU), its place in the world, and the files silo-track writes.
//
//   measure_agreement(track, agreement)        per frame: fitted-vs-observed IoU, cut by the edge?
//   place_in_world(track, agreement, o, world) on the floor in metres, feet locked (world_stage.hpp)
//   poses_csv / points20_json / report_json    the text outputs
//   write_animation(track, world, dir, ...)    track.glb (and .gltf), track.bvh, trajectory.csv
//   write_energy_svg(track, agreement, ...)    the per-frame energy plot
//
// The writers are formats/ (silo/io/track_export.hpp, svg_plot.hpp, text_output.hpp); this only
// takes the track to them.  Allocates (the pipeline layer).
#pragma once

#include "silo/pipeline/clip_input.hpp"
#include "silo/pipeline/clip_tracker.hpp"
#include "silo/pipeline/stage_messages.hpp"
#include "silo/pipeline/world_stage.hpp"

#include "silo/io/frame_source.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace silo::pipeline {

/// Fitted-vs-observed agreement, per frame.
struct clip_agreement {
    std::vector<double> iou;             ///< 0 for a frame not tracked
    std::vector<std::uint8_t> at_border; ///< the observed silhouette touches the image's edge (entering, leaving)
    /// Frames the chain tracked: a skipped one (no usable silhouette) holds an interpolated pose
    /// for the animation, but nothing was fitted there, so it is neither drawn nor scored.
    std::vector<std::uint8_t> tracked;
    iou_summary summary;                 ///< over the tracked frames, clear of the edge, at it, all
};

/// Per frame, what measure_agreement compared: the observed mask and the fitted silhouette
/// (all 0 for an untracked frame), both width x height, 0 or 255.  Return false to stop.
using agreement_visitor = std::function<bool(std::size_t frame, const std::vector<std::uint8_t>& observed,
                                             const std::vector<std::uint8_t>& fitted)>;

/// Render every frame's fitted silhouette and compare it with the mask the tracker saw.
/// False only when `visit` stopped it.
bool measure_agreement(const clip_track& track, clip_agreement& out, const agreement_visitor& visit = {});

/// What draw_agreement writes besides measuring.
struct overlay_options {
    std::string dir;                          ///< OUTDIR: overlays/overlay_NNNNN.png, overlays.png, fitted/
    bool overlays = true;                     ///< the fitted silhouette and skeleton over every frame
    bool save_fitted = false;                 ///< fitted/fitted_NNNNNN.png (by the source's frame number)
    silo::io::frame_source* frames = nullptr; ///< the input read again, to draw over its colour frames; null: the masks
    std::string input_name;                   ///< for the message when `frames` differs the second time
    std::function<void(std::size_t done, std::size_t total)> progress; ///< unset: silent
};

/// measure_agreement, and the overlays (a contact sheet of 16 of them too) and fitted silhouettes
/// written as it goes.  Nothing is drawn where nothing was tracked.
bool draw_agreement(const clip_track& track, const overlay_options& options, clip_agreement& out, pipeline_error& error);

/// The clip on the floor in metres, frames first..last tracked, feet locked (world_stage.hpp).
bool place_in_world(const clip_track& track, const clip_agreement& agreement, const world_stage_options& options,
                    world_stage_result& out, std::string& error);

/// poses.csv: "frame,<38 parameter names>" then a row a frame (%.9g), camera-relative.
std::string pose_csv_header();
void append_pose_csv_row(std::string& csv, std::size_t frame, const silo::pose_vector& pose);
std::string poses_csv(const clip_track& track);

/// points20.json: the 20 points of interest a frame in the input's pixels (x, y, depth), the layout
/// of silo-render's truth.json.  `source` and `library` are file names for the record.
std::string points20_json(const clip_track& track, std::string_view source, std::string_view library);

/// track.glb (binary glTF; also track.gltf + .bin when `gltf_text`), track.bvh and trajectory.csv
/// into `dir`, each written atomically.
bool write_animation(const clip_track& track, const world_stage_result& world, const std::string& dir, bool gltf_text,
                     std::string& error);

/// energy.svg: zeta, lambda x Delta and 1 - IoU per frame.
bool write_energy_svg(const clip_track& track, const clip_agreement& agreement, const std::string& path,
                      const std::string& title, std::string& error);

/// What report.json says beyond the track: the run's inputs and the driver's own timings.
struct report_context {
    std::string input, library;     ///< as given
    std::string input_kind = "masks", background = "none", overlay_on = "none";
    std::size_t library_views = 0, library_neighbours = 0;
    double delay_seconds = 0;       ///< online
    double seconds_read = 0, seconds_overlays = 0, seconds_export = 0, seconds_world = 0;
    double seconds_segment_decode = 0, seconds_segment = 0;
};

/// The report's account of the input (its kind, background, segmentation times) and the library.
report_context report_context_for(const clip_input& input, const std::string& library_path, const silo::pose_library_view& lib);

/// report.json (settings, fit, labels, body, timings, energy, IoU, world, per frame).
std::string report_json(const clip_track& track, const clip_options& options, const clip_agreement& agreement,
                        const world_stage_result& world, const world_stage_options& world_options,
                        const report_context& context);

/// Frames per second of the tracking itself (push, chain, fit, smoothing, refinement).
double tracking_fps(const clip_track& track);

} // namespace silo::pipeline
