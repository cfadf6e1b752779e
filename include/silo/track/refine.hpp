// silo/track/refine.hpp - refinement of the smoothed track against the
// observations (paper §2.4, Eq. 6).
//
// What: the smoothed poses still carry the library's quantisation: a walk
//   not in the library is matched by the nearest stored poses.  Refinement
//   searches, block by block, over the spline coefficients that generate the
//   block's frames (spline_smooth.hpp), minimising the mean over the block of
//   zeta between the rendered pose and the observed silhouette
//   (silhouette_energy.hpp) by Nelder-Mead simplex.
//   What it searches: an offset (c0) and, optionally, a rate (c1) for a
//   chosen set of parameters - by default the ones a side view shows best
//   (hips, knees, ankles, shoulders, elbows, torso pitch, neck and head
//   flexion, yaw and the image placement).  All 38 x 3 coefficients would be 114 dimensions: far too
//   many for a simplex with a few hundred evaluations.
//   Early cutoff (§2.4: "stop early so the pose does not drift far from known
//   poses"): an evaluation budget, a tolerance, and a trust region - an
//   offset beyond max_angle_change (radians; image terms in proportion) is
//   penalised steeply - so the result stays near the chained library poses.
//   Joint limits are respected by clamping to the body model's ranges.
// Input -> output: coefficients of n frames x 38, observations per frame ->
//   the coefficients of one block, improved in place; report of the energies.
// Memory: the simplex (nelder_mead<MaxDim>) and scratch are the caller's; no allocation.
#pragma once

#include "silo/body/body_dimensions.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/track/nelder_mead.hpp"
#include "silo/track/silhouette_energy.hpp"
#include "silo/track/spline_smooth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <span>

namespace silo {

/// The parameters refined by default: those a side view constrains (others hardly change the silhouette).
inline constexpr std::array<pose_parameter, 19> default_refined_parameters = {
    pose_parameter::neck_flexion,         pose_parameter::head_flexion,         pose_parameter::torso_pitch,
    pose_parameter::torso_yaw,            pose_parameter::l_hip_flexion,        pose_parameter::r_hip_flexion,
    pose_parameter::l_knee_flexion,       pose_parameter::r_knee_flexion,       pose_parameter::l_ankle_dorsiflexion,
    pose_parameter::r_ankle_dorsiflexion, pose_parameter::l_shoulder_forward,   pose_parameter::r_shoulder_forward,
    pose_parameter::l_shoulder_elevation, pose_parameter::r_shoulder_elevation, pose_parameter::l_elbow_flexion,
    pose_parameter::r_elbow_flexion,      pose_parameter::image_tx,             pose_parameter::image_ty,
    pose_parameter::image_scale,
};

struct refine_options {
    nelder_mead_options search{300, 0.01}; ///< evaluations per block, tolerance (pixels of mean zeta)
    bool rates = true;                      ///< also search each parameter's rate (c1), not only its offset
    double max_angle_change = 0.35;         ///< trust region of an angle offset (radians, ~20 degrees)
    double angle_step = 0.08;               ///< initial simplex step of an angle offset (radians)
    std::size_t restarts = 2;               ///< the budget is split into restarts + 1 simplex runs
    body_shape shape = body_shape::normal;  ///< the body model rendered
    std::span<const pose_parameter> parameters = default_refined_parameters;
};

struct refine_block_report {
    double before = 0, after = 0;  ///< mean zeta (pixels) over the block's observed frames
    std::size_t evaluations = 0;   ///< energy evaluations (each renders the block's frames)
    std::size_t frames = 0;        ///< observed frames in the block
};

/// Refine block b of `coeffs` (n frames x pose_parameter_count, spline_coefficient_count doubles; torso yaw
/// unwrapped, as smooth_poses fits it).
/// @param[in] obs      n entries: the observation of every frame, nullptr where there is none (skipped frames)
/// @param[in] scratch  silhouette_energy_workspace_bytes(max region pixels, frame width)
/// @param[in] nm       the simplex's storage (MaxDim >= 2 x parameters)
template <std::size_t MaxDim>
refine_block_report refine_spline_block(const body_dimensions& dims, std::span<double> coeffs, std::size_t n,
                                        std::size_t b, std::span<const refinement_observation* const> obs,
                                        std::span<std::byte> scratch, nelder_mead<MaxDim>& nm,
                                        const refine_options& o = {}, const spline_options& so = {}) noexcept {
    refine_block_report rep;
    constexpr std::size_t d = pose_parameter_count;
    if (b >= spline_block_count(n, so) || obs.size() < n || coeffs.size() < spline_coefficient_count(n, d, so)) return rep;
    const std::size_t start = spline_block_start(b, n, so), len = spline_block_size(n, so);
    for (std::size_t f = start; f < start + len; ++f) rep.frames += obs[f] != nullptr;
    if (rep.frames == 0) return rep;
    const std::size_t np = std::min(o.parameters.size(), o.rates ? MaxDim / 2 : MaxDim);
    const std::size_t dims_x = o.rates ? 2 * np : np;
    std::array<double, 2 * d> base{}; // the block's original c0, c1 of every parameter
    for (std::size_t j = 0; j < d; ++j) {
        base[j] = coeffs[(b * 3 + 0) * d + j];
        base[d + j] = coeffs[(b * 3 + 1) * d + j];
    }
    // Per-parameter scale: angles in radians; image offsets relative to the figure (scale is pixels
    // per metre, so 1 cm of the figure is 0.01 * scale pixels).
    const double px_per_m = std::max(1.0, std::abs(base[index(pose_parameter::image_scale)]));
    auto unit = [&](pose_parameter p) {
        if (p == pose_parameter::image_tx || p == pose_parameter::image_ty) return 0.2 * px_per_m; // 20 cm per "radian"
        if (p == pose_parameter::image_scale) return 0.25 * px_per_m;
        return 1.0;
    };
    const double half_len = 0.5 * static_cast<double>(len - 1);
    auto apply = [&](std::span<const double> x) {
        for (std::size_t k = 0; k < np; ++k) {
            const auto j = static_cast<std::size_t>(index(o.parameters[k]));
            coeffs[(b * 3 + 0) * d + j] = base[j] + x[k] * unit(o.parameters[k]);
            if (o.rates) coeffs[(b * 3 + 1) * d + j] = base[d + j] + x[np + k] * unit(o.parameters[k]) / std::max(half_len, 1.0);
        }
    };
    auto energy = [&](std::span<const double> x) -> double {
        double penalty = 0;
        for (std::size_t k = 0; k < x.size(); ++k) {
            const double excess = std::abs(x[k]) - o.max_angle_change;
            if (excess > 0) penalty += 1e3 * excess;
        }
        apply(x);
        double sum = 0;
        std::array<double, d> row{};
        for (std::size_t f = start; f < start + len; ++f) {
            if (!obs[f]) continue;
            evaluate_spline_frame(coeffs, n, d, f, row.data(), so);
            pose_vector q;
            for (std::size_t j = 0; j < d; ++j) {
                const pose_parameter_info& info = pose_parameter_table[j];
                q[static_cast<int>(j)] = info.kind == joint_kind::circular || info.kind == joint_kind::image
                                             ? row[j]
                                             : std::clamp(row[j], info.min, info.max);
            }
            sum += silhouette_energy(dims, q, *obs[f], scratch, o.shape);
        }
        return sum / static_cast<double>(rep.frames) + penalty;
    };
    // The budget is spent in rounds, each restarting the simplex at the best point so far with
    // a smaller step: in tens of dimensions a single simplex degenerates (flattens) long before
    // its budget is spent, and a restart is the usual remedy.
    std::array<double, MaxDim> x{}, step{};
    nelder_mead_result r;
    const std::size_t rounds = std::max<std::size_t>(1, o.restarts + 1);
    double step_size = o.angle_step;
    for (std::size_t round = 0; round < rounds; ++round) {
        for (std::size_t k = 0; k < dims_x; ++k) step[k] = step_size;
        nelder_mead_options so_round = o.search;
        so_round.max_evaluations = std::max<std::size_t>(dims_x + 2, o.search.max_evaluations / rounds);
        const nelder_mead_result rr = nm.minimize(std::span<double>(x.data(), dims_x),
                                                  std::span<const double>(step.data(), dims_x), energy, so_round);
        if (round == 0) r.start_value = rr.start_value;
        r.value = rr.value;
        r.evaluations += rr.evaluations;
        step_size *= 0.5;
    }
    // Every round starts at the best point so far and returns its best vertex, so x is never worse
    // than the start.
    apply(std::span<const double>(x.data(), dims_x));
    rep.before = r.start_value;
    rep.after = r.value;
    rep.evaluations = r.evaluations;
    return rep;
}

} // namespace silo
