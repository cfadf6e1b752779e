// silo/pipeline/clip_tracker.hpp - the whole tracking pipeline over one clip, as a library object:
// masks in, the track out (poses, 20 points, the performer's body, per-frame report).
//
//   silo::pipeline::clip_tracker t;
//   t.start(library, width, height, frames, fps, options, error);
//   for each mask: t.push(mask, number, file, report, error);
//   t.finish(track, error);            // -> clip_track
//
// Batch (the default): every frame's hits are kept; finish() chains the clip (paper §2.3),
// calibrates the performer's body on the frames the chain matched best, chains again with every
// hit laid onto its mask with that body (second order), calibrates again, fits every frame's pose
// to its mask (fit_track.hpp), gives the clip one left and one right (limb_labels.hpp), smooths
// (paper §2.4) and, on request, refines (refine_track.hpp).  Online (options.online.enabled):
// silo::frame_tracker commits each frame after the delay, the body is calibrated on the first
// seconds, each committed pose is fitted to its mask before it is final, and every final pose is
// handed to options.online.on_final_pose as soon as it is final.
//
// WHY a layer of its own (pipeline/, above include/silo and formats/): this is the batch side.  It
// allocates once per clip (the kept masks, the tracker's storage, the second pass) and may keep
// the whole clip, which the header-only core never does; the core's stages stay caller-owned and
// allocation-free, and this only runs them in order.  silo-track is this object plus option
// parsing and output files (clip_outputs.hpp).
#pragma once

#include "silo/body/body_dimensions.hpp"
#include "silo/body/body_proportions.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/io/points_json.hpp"
#include "silo/library/pose_library.hpp"
#include "silo/pipeline/clip_masks.hpp"
#include "silo/pipeline/fit_track.hpp"
#include "silo/pipeline/refine_track.hpp"
#include "silo/track/limb_labels.hpp"
#include "silo/track/refine.hpp"
#include "silo/track/spline_smooth.hpp"
#include "silo/track/tracker.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace silo::pipeline {

/// The tracker used throughout: up to 128 candidates a frame.
using clip_chain = silo::tracker<128>;

/// The chain (paper §2.3).  Unset choices depend on batch or online (resolved in start()).
struct chain_stage_options {
    silo::tracker_options tracker = [] {
        silo::tracker_options t;
        t.lambda = 0.5f;  // measured with the body pass (docs/tracking-foreign.md): 0.5 beats 1 on the side walks
        t.lambda2 = 1.0f; // the second-order chain's, the second pass's by default
        return t;
    }();
    /// Unset: batch chains first order (its second pass is second order); online with the body
    /// pass, second order (the first-order chain swaps legs on side walks: 10.2 against 3.8 px).
    std::optional<bool> second_order;
    /// Hits a frame.  Unset: the lookup's 50 in batch; online with the body pass and the second-order
    /// chain, 30 (more accurate than 50 on the foreign clips, and the tracker within 512 KB).
    std::optional<std::size_t> hits;
    /// Unset: per-view (faster) in batch, bounded memory online (docs/embedded.md).
    std::optional<bool> per_view_lookup;
};

/// The performer's body: calibration, the second pass, the per-frame fit (docs/body-model.md).
struct body_stage_options {
    bool calibrate = true;        ///< estimate the body on the frames the chain matched best
    bool fit_frames = true;       ///< lay every tracked frame's pose onto its mask with the body
    bool model_landmarks = false; ///< start and prior: the standard figure's template (else the capture convention)
    std::optional<silo::body_proportions> start_body; ///< a body to start from (silo-track --body)
    std::size_t second_pass_hits = 20; ///< the best hits by the body's zeta in the second chain (0: no second pass)
    std::size_t placed_hits = clip_chain::default_placed_hits; ///< of those, laid on with the body (0: all)
    double calibration_seconds = 2.0;  ///< online: the body is calibrated on the frames of the first seconds
    /// Online: calibrations over those frames, each on the poses the last one fitted (docs/api.md:
    /// 2 measured closer to batch than 1, vertically on 9 of the 10 foreign clips).
    std::size_t online_calibrations = 2;
    /// Online: chain the held frames again with the first calibrated body before fitting them, as
    /// batch's second pass does (docs/tracking-foreign.md: the vertical error 6.51 -> 5.84 px, the
    /// foreign clips' mean; batch 5.35).
    bool online_rechain = true;
    fit_track_options fit{};
};

/// One left and one right through the clip (limb_labels.hpp).
struct label_stage_options {
    bool relabel = true;
    std::size_t lag = 8; ///< frames of look-ahead
    silo::limb_label_options limbs{};
};

/// Spline smoothing (paper §2.4).
struct smooth_stage_options {
    bool enabled = true;
    silo::spline_options spline{};
};

/// Refinement of the smoothed track against the masks (paper §2.4, Eq. 6); batch only.
struct refine_stage_options {
    bool enabled = false;
    silo::refine_options refine{};
};

/// Online: commit after a delay, poses handed out as they become final.
struct online_stage_options {
    bool enabled = false;
    double delay_seconds = 0.5;
    /// Each frame's final pose, in frame order, as soon as it is final (the rest at finish()).
    std::function<void(std::size_t frame, const silo::pose_vector& pose)> on_final_pose;
};

/// Research studies of the first-order chain (chain_studies.hpp); batch only.
struct study_stage_options {
    long convergence_runs = 0; ///< paper Fig. 13 (0: not run)
    long seed = 1;
    bool prefixes = false;     ///< paper Fig. 14
};

struct clip_options {
    chain_stage_options chain{};
    body_stage_options body{};
    label_stage_options labels{};
    smooth_stage_options smooth{};
    refine_stage_options refine{};
    online_stage_options online{};
    study_stage_options studies{};
    /// Batch: per frame, the hit closest to these truth points instead of the chain's choice.
    const silo::io::points_file* oracle = nullptr;
};

/// One frame of the track.
struct clip_frame {
    silo::tracker_frame_report report{};
    double seconds = 0;      ///< push() time
    double zeta = 0;         ///< chosen candidate's silhouette mismatch (pixels)
    double motion = 0;       ///< Delta to the previous chosen frame (pixels), 0 for the first
    std::int32_t state = -1; ///< the chain's state (silo::viterbi_skipped: not tracked)
    std::int64_t number = 0; ///< the source's frame number
    std::string file;        ///< the image it came from (empty for video)
};

/// What finish() gives: the track of the clip.
struct clip_track {
    int width = 0, height = 0;
    double fps = 30;
    std::vector<clip_frame> frames;
    std::vector<std::int32_t> path;        ///< the chain's states
    std::vector<double> smoothed;          ///< n x 38, row-major: the output poses (poses.csv)
    std::vector<silo::pose_vector> poses;  ///< the same, as pose vectors
    silo::body_dimensions body{};          ///< the performer's body the poses are of
    clip_masks masks;                      ///< the masks the tracker saw (run-length encoded)
    std::size_t skipped = 0;               ///< frames without a usable silhouette
    silo::tracker_options chain{};         ///< the chain's settings as used
    fit_track_report fit{};
    bool second_pass = false;
    std::size_t second_pass_hits = 0;
    silo::relabel_report labels{};
    bool relabelled = false;
    refine_track_report refinement{};
    std::size_t delay_frames = 0, lines_while_streaming = 0; ///< online
    std::size_t tracker_storage_bytes = 0, frame_tracker_storage_bytes = 0;
    struct stage_seconds {
        double track = 0, chain = 0, fit = 0, second_pass = 0, smooth = 0, refine = 0;
    } seconds;
    std::string study_convergence_json, study_prefixes_json; ///< when asked for

    std::size_t size() const { return frames.size(); }
    bool tracked(std::size_t f) const { return path[f] != silo::viterbi_skipped; }
};

class clip_tracker {
public:
    clip_tracker();
    ~clip_tracker();
    clip_tracker(const clip_tracker&) = delete;
    clip_tracker& operator=(const clip_tracker&) = delete;

    /// Start a clip of `width` x `height` masks.  `max_frames`: batch, the frames the clip has at
    /// most (its window); online it is not used.  `lib` must outlive the tracker.
    bool start(const silo::pose_library_view& lib, int width, int height, std::size_t max_frames, double fps,
               const clip_options& options, std::string& error);

    /// Track one mask (0 background).  `report.status` says whether the frame was tracked or skipped
    /// (or a tracker error); false only for an internal error, described in `error`.
    bool push(silo::mask_view mask, std::int64_t number, std::string file, silo::tracker_frame_report& report,
              std::string& error);

    /// The rest of the pipeline; the track out.
    bool finish(clip_track& out, std::string& error);

    /// Frames push() takes in batch (the window).
    std::size_t capacity() const;
    /// The chain's tracker (for what looks at the latest frame's candidates: silo-track --feedback).
    const clip_chain& chain() const;
    /// The chain's settings as resolved for this clip.
    const silo::tracker_options& chain_options() const;
    std::size_t tracker_storage_bytes() const;
    std::size_t frame_tracker_storage_bytes() const;

private:
    struct impl;
    std::unique_ptr<impl> p_;
};

} // namespace silo::pipeline
