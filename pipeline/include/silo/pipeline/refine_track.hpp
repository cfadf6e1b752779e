// silo/pipeline/refine_track.hpp - the batch pipeline's refinement pass (paper §2.4, Eq. 6): the
// smoothed poses' spline blocks, refined one after another against the observed masks.
//
// The core (silo/track/refine.hpp) refines one block; this drives it over a
// clip: it fits the splines, keeps the observations of the frames the
// current block covers (a ring of one block's frames, allocated once, so
// memory does not grow with the clip), refines each block in order (a block sees its predecessor's
// refined coefficients through the blend) and evaluates the result.
#pragma once

#include "silo/track/refine.hpp"
#include "silo/track/spline_smooth.hpp"
#include "silo/track/tracker.hpp"

#include <algorithm>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

namespace silo::pipeline {

struct refine_track_report {
    double before = 0, after = 0;  ///< mean zeta (pixels) over refined frames, before and after
    std::size_t blocks = 0, evaluations = 0, frames = 0;
    std::vector<double> block_before, block_after;
};

/// @param[in,out] poses  n x 38 chained poses (skipped frames filled) in; refined, smoothed poses out
/// @param[in] mask_of    the observed mask of frame f (an empty view for a skipped frame); called in
///                       frame order, each frame about twice
inline bool refine_track(const body_dimensions& dims, std::vector<double>& poses, std::size_t n, int width, int height,
                         const std::function<mask_view(std::size_t)>& mask_of, const refine_options& ro,
                         const spline_options& so, refine_track_report& rep) {
    constexpr std::size_t d = pose_parameter_count;
    const std::size_t yaw = std::size_t(index(pose_parameter::torso_yaw));
    if (n < 3) return true;
    unwrap_angles(poses, n, d, yaw);
    std::vector<double> coeffs(spline_coefficient_count(n, d, so));
    if (fit_spline_blocks(poses, n, d, coeffs, so) != spline_status::ok) return false;
    const std::size_t max_roi = std::size_t(width) * std::size_t(height);
    std::vector<std::byte> scratch(std::max(silhouette_energy_workspace_bytes(max_roi, width),
                                            refinement_observe_workspace_bytes(width, height)));
    std::vector<const refinement_observation*> obs(n, nullptr);
    auto nm = std::make_unique<nelder_mead<2 * default_refined_parameters.size()>>();
    const std::size_t blocks = spline_block_count(n, so), len = spline_block_size(n, so);
    // A block needs the observations of its own `len` frames only, and block starts only grow, so
    // frame f lives in slot f % len: all storage is allocated here, none per frame.
    const std::size_t slot_bytes = refinement_observation_bytes(max_roi);
    std::vector<std::byte> slots(len * slot_bytes);
    std::vector<refinement_observation> slot_obs(len);
    std::vector<std::size_t> slot_frame(len, n); // n: empty
    rep = {};
    double sum_before = 0, sum_after = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::size_t start = spline_block_start(b, n, so);
        for (std::size_t f = start; f < start + len; ++f) {
            const std::size_t k = f % len;
            if (slot_frame[k] == f) continue; // observed for the previous block
            if (slot_frame[k] < n) obs[slot_frame[k]] = nullptr;
            slot_frame[k] = f;
            const mask_view m = mask_of(f);
            if (!m.empty() && observe_for_refinement(m, std::span<std::byte>(slots).subspan(k * slot_bytes, slot_bytes),
                                                     scratch, max_roi, slot_obs[k]))
                obs[f] = &slot_obs[k];
        }
        const refine_block_report r = refine_spline_block(dims, coeffs, n, b, obs, scratch, *nm, ro, so);
        rep.block_before.push_back(r.before);
        rep.block_after.push_back(r.after);
        rep.evaluations += r.evaluations;
        sum_before += r.before * double(r.frames);
        sum_after += r.after * double(r.frames);
        rep.frames += r.frames;
        ++rep.blocks;
    }
    rep.before = rep.frames ? sum_before / double(rep.frames) : 0;
    rep.after = rep.frames ? sum_after / double(rep.frames) : 0;
    std::vector<double> out(n * d);
    if (evaluate_spline_blocks(coeffs, n, d, out, so) != spline_status::ok) return false;
    for (std::size_t f = 0; f < n; ++f) {
        for (std::size_t j = 0; j < d; ++j) {
            const pose_parameter_info& info = pose_parameter_table[j];
            double v = out[f * d + j];
            if (info.kind != joint_kind::circular && info.kind != joint_kind::image) v = std::clamp(v, info.min, info.max);
            out[f * d + j] = v;
        }
        out[f * d + yaw] = wrap_angle(out[f * d + yaw]);
    }
    poses.swap(out);
    return true;
}

} // namespace silo::pipeline
