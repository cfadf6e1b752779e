// silo/track/body_calibration.hpp - estimate the performer's body from the
// observed silhouettes, jointly with the poses of the frames that fit best.
//
// What: the library is rendered with the standard figure, but a performer has
//   their own proportions; points computed on the standard body sit where the
//   standard body has them (on a foreign walker: pelvis and shoulders ~11 px low
//   on a 150 px figure, issue 12).  Calibration takes a chained track, picks up to
//   `frames` frames whose silhouettes the chain matched best (lowest zeta, not cut
//   by the image edge, spread over the clip so one pose cannot dominate), and fits
//   the body (the visible proportions of body_proportions.hpp: segment lengths,
//   shoulder and hip widths, girths) and those frames' poses together by damped
//   least squares (silhouette_fit.hpp).  The invisible template points (pelvis
//   height, chest drop) and the foot pitch stay at the prior's means.
// Input -> output: per-frame zeta and usability, then observations and poses of
//   the chosen frames -> body_proportions.
// Memory: the caller's silhouette_fit object (allocate once); nothing else.
// Errors: the fit's status (no observation: the standard body is kept).
#pragma once

#include "silo/body/body_proportions.hpp"
#include "silo/track/silhouette_fit.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <span>

namespace silo {

/// The body proportions calibration estimates (indices into body_proportions::as_array()).
/// The joint conventions (is_joint_convention: pelvis height, shoulder and chest drop, head top, foot
/// pitch) are not among them: no silhouette shows them, so they keep the prior's values.
inline constexpr std::array<std::size_t, 17> calibrated_body_parameters = [] {
    using bp = body_proportion;
    const bp list[] = {bp::trunk,          bp::head_neck, bp::upper_arm,     bp::lower_arm, bp::hand,      bp::upper_leg,
                       bp::lower_leg,      bp::foot,      bp::shoulder_width, bp::hip_width, bp::torso_top,
                       bp::torso_width, bp::torso_depth,  bp::arm_girth, bp::leg_girth, bp::head_size,
                       bp::foot_girth};
    std::array<std::size_t, 17> a{};
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = index(list[i]);
    return a;
}();

/// Every pose parameter: the per-frame unknowns of a fit (the priors hold what the view cannot show).
inline constexpr std::array<pose_parameter, pose_parameter_count> all_pose_parameters = [] {
    std::array<pose_parameter, pose_parameter_count> a{};
    for (std::size_t i = 0; i < pose_parameter_count; ++i) a[i] = static_cast<pose_parameter>(i);
    return a;
}();

/// Choose up to out.size() calibration frames: among the usable frames, the better half by zeta,
/// then evenly spread over time.  @return how many were written (frame indices, increasing)
inline std::size_t select_calibration_frames(std::span<const float> zeta, std::span<const bool> usable,
                                             std::span<std::size_t> out, std::span<std::size_t> scratch) noexcept {
    const std::size_t n = std::min({zeta.size(), usable.size(), scratch.size()});
    std::size_t m = 0;
    for (std::size_t f = 0; f < n; ++f)
        if (usable[f]) scratch[m++] = f;
    if (m == 0 || out.empty()) return 0;
    // The better half (at least out.size() frames when there are that many).
    const std::size_t keep = std::min(m, std::max(out.size(), (m + 1) / 2));
    std::nth_element(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(keep - 1), scratch.begin() + static_cast<std::ptrdiff_t>(m),
                     [&](std::size_t a, std::size_t b) { return zeta[a] < zeta[b]; });
    std::sort(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(keep));
    const std::size_t k = std::min(out.size(), keep);
    for (std::size_t i = 0; i < k; ++i) out[i] = scratch[(2 * i + 1) * keep / (2 * k)];
    return k;
}

/// The per-frame fit's settings, batch and online: 4 iterations (measured: 8 gain < 0.1 px on the
/// foreign walks at twice the time).  pose_parameters empty: all of them.
inline silhouette_fit_options frame_fit_options() noexcept {
    silhouette_fit_options o;
    o.iterations = 4;
    return o;
}

struct body_calibration_options {
    silhouette_fit_options fit{};          ///< its pose_parameters / body_parameters are set by calibrate_body
    std::span<const std::size_t> body_parameters = calibrated_body_parameters;
    std::span<const pose_parameter> pose_parameters = all_pose_parameters;
    int iterations = 6;
};

/// Fit the body and the frames' poses.  @param[in,out] body  start (usually the standard proportions) -> fitted
template <std::size_t MaxFrames>
fit_report calibrate_body(silhouette_fit<MaxFrames>& fitter, body_proportions& body, std::span<fit_frame> frames,
                          const body_calibration_options& o = {}) noexcept {
    silhouette_fit_options f = o.fit;
    f.body_parameters = o.body_parameters;
    f.pose_parameters = o.pose_parameters;
    f.iterations = o.iterations;
    return fitter.fit(body, frames, f);
}

} // namespace silo
