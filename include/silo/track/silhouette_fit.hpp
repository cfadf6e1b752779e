// silo/track/silhouette_fit.hpp - fit poses, and optionally the body, to observed
// silhouettes by damped least squares: the engine of per-clip body calibration
// and of the per-frame fit that lays the chosen poses onto the masks.
//
// What: unknowns are a shared body (a subset of body_proportions, body_proportions.hpp)
//   and, per frame, a subset of the pose vector (joint angles and the image
//   placement).  The cost is, summed over frames, the outline residuals of
//   outline_energy.hpp (observed border -> figure outline and figure outline ->
//   observed border, each a mean square in pixels^2, with a Huber weight so a bag
//   or a shadow cannot dominate) plus Gaussian priors: each pose unknown about its
//   prior value (the chained library pose: the fit must stay near known poses,
//   paper §2.4), and the body about the anthropometric means of
//   body_proportion_ranges().  Levenberg-Marquardt: the Jacobian by forward
//   differences (the visible outline samples and their weights frozen per
//   linearisation so the differences see a smooth function), the normal equations
//   solved by eliminating each frame's pose block (a Schur complement on the body
//   block, as in bundle adjustment), Marquardt's diagonal damping, a step kept
//   only if the true cost falls.
// Input -> output: frames (observation, pose, prior pose) + body -> better poses
//   and body, in place; a report of the cost and zeta before and after.
// Complexity: per iteration, frames x (1 + pose unknowns + body unknowns) outline
//   evaluations (~15 us each) and small dense solves.
// Memory: the fitter object holds its Jacobian and normal-equation blocks
//   (silhouette_fit<MaxFrames>: about 150 kB + 17 kB per frame); allocate it once
//   (it is large for the stack), fit() allocates nothing.
// Errors: fit_status (too many frames or unknowns, no observation); a frame whose
//   observation is missing is left as it is.
#pragma once

#include "silo/body/body_outline.hpp"
#include "silo/body/body_proportions.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/track/outline_energy.hpp"
#include "silo/track/silhouette_energy.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace silo {

/// One frame of a fit: what it sees, its pose (improved in place) and the pose its prior pulls to.
struct fit_frame {
    const refinement_observation* obs = nullptr;
    pose_vector pose = pose_vector::Zero();
    pose_vector prior = pose_vector::Zero();
    double weight = 1.0; ///< this frame's share of the silhouette term
};

struct silhouette_fit_options {
    std::span<const pose_parameter> pose_parameters; ///< per-frame unknowns (empty: poses fixed)
    std::span<const std::size_t> body_parameters;    ///< indices into body_proportions::as_array() (empty: body fixed)
    double angle_sd = 0.35;       ///< prior spread of a joint angle about its prior (radians)
    double placement_sd = 0.25;   ///< prior spread of image_tx, image_ty, in model metres (times image_scale)
    double scale_sd = 0.10;       ///< prior spread of image_scale, relative
    double body_prior_weight = 1; ///< weight of the anthropometric prior (1: the spreads as they are)
    double huber_px = 2.5;        ///< residuals beyond this (pixels) are down-weighted (Huber)
    /// Weight of a frame's silhouette term (a mean square, pixels^2) against one prior spread squared.
    /// WHY not 1: the mean over ~500 border samples stands for many independent pixel measurements
    /// (about this many once neighbours' correlation is allowed for, at ~1 px noise), so the data must
    /// outweigh a one-spread move of the priors where it constrains something.
    double data_weight = 40;
    /// Prior spread (pixels) of the depth of every part's far end relative to its near end, about the
    /// prior pose's.  WHY: a parallel view does not see depth; without this the fit would turn limbs
    /// towards or away from the camera to fit a pixel of outline, and the depth comes from the library.
    double depth_sd_px = 1.0;
    int iterations = 8;           ///< Levenberg-Marquardt iterations at most
    double min_relative_gain = 1e-3; ///< stop when an accepted step gains less than this fraction of the cost
    body_shape shape = body_shape::normal;
    outline_energy_options energy{};
    /// The body prior: mean, spread and bounds of every proportion (body_proportions.hpp).
    std::array<proportion_range, body_proportion_count> body_prior = body_proportion_ranges();
};

enum class fit_status : std::uint8_t { ok = 0, too_many_frames, too_many_unknowns, no_observation };

struct fit_report {
    fit_status status = fit_status::ok;
    double cost_before = 0, cost_after = 0; ///< the least-squares cost (silhouette + priors)
    double zeta_before = 0, zeta_after = 0; ///< mean zeta (pixels) over the observed frames
    int iterations = 0;
    std::size_t evaluations = 0;            ///< outline evaluations
};

namespace detail {
inline double pose_prior_sd(pose_parameter p, const pose_vector& prior, const silhouette_fit_options& o) noexcept {
    const double s = std::max(1.0, std::abs(prior[index(pose_parameter::image_scale)]));
    if (p == pose_parameter::image_tx || p == pose_parameter::image_ty) return o.placement_sd * s;
    if (p == pose_parameter::image_scale) return o.scale_sd * s;
    return o.angle_sd;
}
inline double pose_step(pose_parameter p, const pose_vector& q) noexcept {
    if (p == pose_parameter::image_tx || p == pose_parameter::image_ty) return 0.25;
    if (p == pose_parameter::image_scale) return 2e-3 * std::max(1.0, std::abs(q[index(pose_parameter::image_scale)]));
    return 0.01;
}
inline double body_step(std::size_t i) noexcept {
    return is_girth(static_cast<body_proportion>(i)) || i == index(body_proportion::foot_pitch) ? 0.01 : 0.002;
}
/// Keep an angle within the body model's range (circular and image entries are free).
inline double clamp_parameter(std::size_t j, double v) noexcept {
    const pose_parameter_info& info = pose_parameter_table[j];
    if (info.kind == joint_kind::circular || info.kind == joint_kind::image) return v;
    return std::clamp(v, info.min, info.max);
}
} // namespace detail

template <std::size_t MaxFrames = 16, std::size_t MaxPose = pose_parameter_count, std::size_t MaxBody = 20,
          std::size_t MaxObserved = 160>
class silhouette_fit {
public:
    static constexpr std::size_t max_residuals = MaxObserved + outline_sample_count + body_part_count + 1;
    static constexpr std::size_t max_columns = MaxPose + MaxBody;

    /// Fit `frames` (at most MaxFrames) and, when o.body_parameters is not empty, `body`.
    fit_report fit(body_proportions& body, std::span<fit_frame> frames, const silhouette_fit_options& o) noexcept {
        fit_report rep;
        const std::size_t nf = frames.size(), np = o.pose_parameters.size(), nb = o.body_parameters.size();
        if (nf > MaxFrames) return fail(rep, fit_status::too_many_frames);
        if (np > MaxPose || nb > MaxBody) return fail(rep, fit_status::too_many_unknowns);
        if (o.energy.max_observed_points > MaxObserved) return fail(rep, fit_status::too_many_unknowns);
        std::size_t observed = 0;
        for (const fit_frame& f : frames) observed += f.obs != nullptr;
        if (observed == 0) return fail(rep, fit_status::no_observation);
        opt_ = o;
        evaluations_ = 0;
        body_dimensions dims = make_body_dimensions(body);
        double cost = total_cost(body, dims, frames, &rep.zeta_before);
        rep.cost_before = cost;
        double mu = 1e-3;
        int it = 0;
        for (; it < o.iterations; ++it) {
            // Linearise: per frame the residuals, their Jacobian, and its normal-equation blocks.
            a_.setZero(nb, nb);
            gb_.setZero(nb);
            for (std::size_t f = 0; f < nf; ++f) linearize_frame(body, dims, frames[f], f, np, nb);
            add_body_prior(body, nb);
            // Try damped steps until one lowers the cost.
            bool accepted = false;
            for (int tries = 0; tries < 6 && !accepted; ++tries) {
                if (!solve(nf, np, nb, mu)) {
                    mu *= 10;
                    continue;
                }
                body_proportions trial_body = body;
                apply_body_step(trial_body, nb);
                const body_dimensions trial_dims = make_body_dimensions(trial_body);
                for (std::size_t f = 0; f < nf; ++f) {
                    trial_[f] = frames[f].pose;
                    for (std::size_t k = 0; k < np; ++k) {
                        const auto j = static_cast<std::size_t>(index(o.pose_parameters[k]));
                        trial_[f][static_cast<int>(j)] = detail::clamp_parameter(j, trial_[f][static_cast<int>(j)] + dx_[f][k]);
                    }
                }
                const double c = total_cost(trial_body, trial_dims, frames, nullptr, true);
                if (c < cost) {
                    const double gain = (cost - c) / std::max(cost, 1e-12);
                    cost = c;
                    body = trial_body;
                    dims = trial_dims;
                    for (std::size_t f = 0; f < nf; ++f) frames[f].pose = trial_[f];
                    mu = std::max(1e-7, mu / 3);
                    accepted = true;
                    if (gain < o.min_relative_gain) it = o.iterations; // converged
                } else {
                    mu *= 4;
                }
            }
            if (!accepted) break;
        }
        rep.iterations = std::min(it, o.iterations);
        rep.cost_after = total_cost(body, dims, frames, &rep.zeta_after);
        rep.evaluations = evaluations_;
        return rep;
    }

private:
    using mat_pp = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, static_cast<int>(MaxPose), static_cast<int>(MaxPose)>;
    using mat_bp = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, static_cast<int>(MaxBody), static_cast<int>(MaxPose)>;
    using mat_bb = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, static_cast<int>(MaxBody), static_cast<int>(MaxBody)>;
    using vec_p = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, static_cast<int>(MaxPose), 1>;
    using vec_b = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, static_cast<int>(MaxBody), 1>;

    static fit_report fail(fit_report& r, fit_status s) noexcept {
        r.status = s;
        return r;
    }

    /// Directions whose depth the depth prior holds: the 15 part axes and the hip line.
    static constexpr std::size_t depth_terms = body_part_count + 1;

    /// Depth component (toward the camera's line of sight) of each part axis, times its length in pixels.
    static void depth_profile(const body_pose_frames& fk, double scale, float* out) noexcept {
        for (std::size_t j = 0; j < body_part_count; ++j)
            out[j] = static_cast<float>(-scale * (fk.distal[j].z() - fk.proximal[j].z()));
        out[body_part_count] = static_cast<float>(-scale * (fk.proximal[index(body_part::l_upper_leg)].z() -
                                                            fk.proximal[index(body_part::r_upper_leg)].z()));
    }

    /// Residuals (pixels) and weights of one frame at pose q on body d: the outline residuals (with the
    /// linearisation `lin`, computed here when `relinearize`), then the depth prior's terms against
    /// `prior_depth` (depth_profile of the prior pose).
    std::size_t residuals(const body_dimensions& d, const pose_vector& q, const refinement_observation& obs,
                          outline_linearization& lin, bool relinearize, const float* prior_depth, float* out,
                          float* weight) noexcept {
        ++evaluations_;
        body_pose_frames& fk = fk_;
        forward_kinematics(d, q, fk);
        std::array<part_shape, body_part_count> shapes;
        body_part_shapes(d, fk, shapes, opt_.shape);
        outline_shapes(shapes, image_projection::of_pose(q), outline_, 0.5f);
        if (relinearize) outline_linearize(outline_, obs, lin, opt_.energy);
        const std::size_t n = std::min(outline_residual_count(obs, opt_.energy), max_residuals - depth_terms);
        outline_residuals(outline_, obs, lin, std::span<float>(out, n), std::span<float>(weight, n), opt_.energy);
        float dp[depth_terms];
        depth_profile(fk, q[index(pose_parameter::image_scale)], dp);
        // Weight: 1 / sd^2 after the data weight the normal equations apply to every residual.
        const float wd = opt_.depth_sd_px > 0 ? static_cast<float>(1.0 / (opt_.depth_sd_px * opt_.depth_sd_px * opt_.data_weight)) : 0.0f;
        for (std::size_t j = 0; j < depth_terms; ++j) {
            out[n + j] = dp[j] - prior_depth[j];
            weight[n + j] = wd;
        }
        return n + depth_terms;
    }

    /// Parts moved by a pose parameter: its part and every part hanging from it (all of them for the
    /// torso's and the image mapping's).
    static std::uint32_t moved_parts(pose_parameter p) noexcept {
        const pose_parameter_info& info = pose_parameter_table[static_cast<std::size_t>(index(p))];
        if (info.kind == joint_kind::image || info.part == body_part::torso) return (1u << body_part_count) - 1;
        std::uint32_t m = 1u << index(info.part);
        for (std::size_t i = 0; i < body_part_count; ++i) // parents come before children
            if (body_part_parent[i] >= 0 && (m >> body_part_parent[i]) & 1u) m |= 1u << i;
        return m;
    }

    /// The base point's outline and, per observed point, its signed distance to every part: what a
    /// Jacobian column that moves only some parts reuses.
    void cache_base(const refinement_observation& obs) noexcept {
        base_outline_ = outline_;
        base_fk_ = fk_;
        const std::size_t stride = detail::observed_stride(obs, opt_.energy);
        n_obs_ = 0;
        for (std::size_t i = 0; i < obs.border_count && n_obs_ < MaxObserved; i += stride, ++n_obs_) {
            const float x = static_cast<float>(obs.x0 + obs.border[i].x) + 0.5f, y = static_cast<float>(obs.y0 + obs.border[i].y) + 0.5f;
            obs_x_[n_obs_] = x;
            obs_y_[n_obs_] = y;
            for (std::size_t p = 0; p < body_part_count; ++p)
                part_sd_[n_obs_ * body_part_count + p] =
                    base_outline_.part[p].valid ? part_signed_distance(base_outline_.part[p], x, y) : std::numeric_limits<float>::max();
        }
    }

    /// Residuals at pose q when only the parts in `moved` differ from the cached base (same layout and
    /// linearisation as residuals(); the base's values are taken for everything else).
    void residuals_moved(const body_dimensions& d, const pose_vector& q, const refinement_observation& obs,
                         const outline_linearization& lin, const float* prior_depth, std::uint32_t moved, std::size_t n,
                         float* out) noexcept {
        ++evaluations_;
        body_pose_frames fk = base_fk_;
        forward_kinematics_update(d, q, moved, fk); // the base's frames but for the moved parts: the same numbers
        std::array<part_shape, body_part_count> shapes;
        body_part_shapes(d, fk, shapes, opt_.shape);
        const image_projection proj = image_projection::of_pose(q);
        std::array<part_outline, body_part_count>& parts = moved_outline_;
        for (std::size_t p = 0; p < body_part_count; ++p)
            if ((moved >> p) & 1u) outline_part(shapes[p], proj, parts[p], 0.5f);
        const std::size_t n_out = n - depth_terms;
        const std::size_t no = std::min(n_obs_, n_out);
        for (std::size_t i = 0; i < no; ++i) {
            float best = std::numeric_limits<float>::max();
            const float* cached = &part_sd_[i * body_part_count];
            for (std::size_t p = 0; p < body_part_count; ++p)
                if (!((moved >> p) & 1u)) best = std::min(best, cached[p]);
            for (std::uint32_t bits = moved; bits; bits &= bits - 1) {
                const part_outline& o = parts[static_cast<std::size_t>(__builtin_ctz(bits))];
                if (!o.valid) continue;
                const float dx = obs_x_[i] - o.cx, dy = obs_y_[i] - o.cy, reach = best + o.radius;
                if (reach <= 0 || dx * dx + dy * dy >= reach * reach) continue;
                best = std::min(best, part_signed_distance(o, obs_x_[i], obs_y_[i]));
            }
            out[i] = best;
        }
        for (std::size_t p = 0; p < body_part_count; ++p) {
            const bool mv = (moved >> p) & 1u;
            for (std::size_t k = 0; k < outline_directions; ++k) {
                const std::size_t j = no + p * outline_directions + k;
                if (j >= n_out) break;
                if (!mv || !(lin.weight[p * outline_directions + k] > 0)) {
                    out[j] = r0_[j];
                    continue;
                }
                out[j] = parts[p].valid ? detail::observed_signed_distance(obs, parts[p].px[k], parts[p].py[k]) : 0.0f;
            }
        }
        float dp[depth_terms];
        depth_profile(fk, q[index(pose_parameter::image_scale)], dp);
        for (std::size_t j = 0; j < depth_terms; ++j) out[n_out + j] = dp[j] - prior_depth[j];
    }

    /// Huber: the robust cost of one residual (pixels) and its IRLS weight.
    double robust(double r, double& w) const noexcept {
        const double a = std::abs(r), k = opt_.huber_px;
        if (a <= k) {
            w = 1;
            return r * r;
        }
        w = k / a;
        return 2 * k * a - k * k;
    }

    static void prior_depth(const body_dimensions& d, const pose_vector& prior, float* out) noexcept {
        body_pose_frames fk;
        forward_kinematics(d, prior, fk);
        depth_profile(fk, prior[index(pose_parameter::image_scale)], out);
    }

    double pose_prior_cost(const pose_vector& q, const pose_vector& prior) const noexcept {
        double c = 0;
        for (const pose_parameter p : opt_.pose_parameters) {
            const int j = index(p);
            double dq = q[j] - prior[j];
            if (pose_parameter_table[static_cast<std::size_t>(j)].kind == joint_kind::circular) dq = wrap_angle(dq);
            const double z = dq / detail::pose_prior_sd(p, prior, opt_);
            c += z * z;
        }
        return c;
    }

    double body_prior_cost(const body_proportions& b) const noexcept {
        if (opt_.body_parameters.empty()) return 0;
        const auto& ranges = opt_.body_prior;
        const auto a = b.as_array();
        double c = 0;
        for (const std::size_t i : opt_.body_parameters) {
            const double z = (a[i] - ranges[i].mean) / std::max(ranges[i].sd, 1e-9);
            c += opt_.body_prior_weight * z * z;
        }
        return c;
    }

    /// The whole cost at (body, poses); `trial` reads the poses from trial_ instead of the frames.
    double total_cost(const body_proportions& b, const body_dimensions& d, std::span<fit_frame> frames, double* mean_zeta,
                      bool trial = false) noexcept {
        double c = body_prior_cost(b), zsum = 0;
        std::size_t zn = 0;
        for (std::size_t f = 0; f < frames.size(); ++f) {
            const pose_vector& q = trial ? trial_[f] : frames[f].pose;
            c += pose_prior_cost(q, frames[f].prior);
            if (!frames[f].obs) continue;
            outline_linearization lin;
            float pd[depth_terms];
            prior_depth(d, frames[f].prior, pd);
            const std::size_t n = residuals(d, q, *frames[f].obs, lin, true, pd, r0_.data(), w0_.data());
            double s = 0, w;
            for (std::size_t i = 0; i < n; ++i) s += w0_[i] * robust(r0_[i], w);
            c += opt_.data_weight * frames[f].weight * s;
            if (mean_zeta) {
                zsum += outline_mismatch(outline_, *frames[f].obs, opt_.energy);
                ++zn;
            }
        }
        if (mean_zeta) *mean_zeta = zn ? zsum / double(zn) : 0.0;
        return c;
    }

    void linearize_frame(const body_proportions& b, const body_dimensions& d, fit_frame& fr, std::size_t f, std::size_t np,
                         std::size_t nb) noexcept {
        c_[f].setZero(np, np);
        bp_[f].setZero(nb, np);
        gp_[f].setZero(np);
        // Pose prior (always, even without an observation).
        for (std::size_t k = 0; k < np; ++k) {
            const pose_parameter p = opt_.pose_parameters[k];
            const int j = index(p);
            const double sd = detail::pose_prior_sd(p, fr.prior, opt_);
            double dq = fr.pose[j] - fr.prior[j];
            if (pose_parameter_table[static_cast<std::size_t>(j)].kind == joint_kind::circular) dq = wrap_angle(dq);
            c_[f](static_cast<int>(k), static_cast<int>(k)) += 1.0 / (sd * sd);
            gp_[f][static_cast<int>(k)] += dq / (sd * sd);
        }
        if (!fr.obs) return;
        const refinement_observation& obs = *fr.obs;
        outline_linearization lin;
        float pd[depth_terms];
        prior_depth(d, fr.prior, pd);
        const std::size_t n = residuals(d, fr.pose, obs, lin, true, pd, r0_.data(), w0_.data());
        cache_base(obs);
        // Columns: pose unknowns (only the parts a parameter moves are evaluated again), then body unknowns.
        for (std::size_t k = 0; k < np; ++k) {
            const pose_parameter p = opt_.pose_parameters[k];
            pose_vector q = fr.pose;
            const double h = detail::pose_step(p, q);
            q[index(p)] += h;
            residuals_moved(d, q, obs, lin, pd, moved_parts(p), n, r1_.data());
            for (std::size_t i = 0; i < n; ++i) jac_[i * max_columns + k] = static_cast<float>((r1_[i] - r0_[i]) / h);
        }
        const auto base = b.as_array();
        for (std::size_t k = 0; k < nb; ++k) {
            auto a = base;
            const double h = detail::body_step(opt_.body_parameters[k]);
            a[opt_.body_parameters[k]] += h;
            const body_dimensions dk = make_body_dimensions(body_proportions::from_array(a));
            residuals(dk, fr.pose, obs, lin, false, pd, r1_.data(), w1_.data());
            for (std::size_t i = 0; i < n; ++i) jac_[i * max_columns + np + k] = static_cast<float>((r1_[i] - r0_[i]) / h);
        }
        // Normal equations with IRLS weights.
        const double fw = opt_.data_weight * fr.weight;
        for (std::size_t i = 0; i < n; ++i) {
            double w;
            robust(r0_[i], w);
            w *= fw * w0_[i];
            if (w == 0) continue;
            const float* row = &jac_[i * max_columns];
            const double r = r0_[i];
            for (std::size_t k = 0; k < np; ++k) {
                const double jk = w * row[k];
                if (jk == 0) continue;
                gp_[f][static_cast<int>(k)] += jk * r;
                for (std::size_t l = k; l < np; ++l) c_[f](static_cast<int>(k), static_cast<int>(l)) += jk * row[l];
                for (std::size_t l = 0; l < nb; ++l) bp_[f](static_cast<int>(l), static_cast<int>(k)) += jk * row[np + l];
            }
            for (std::size_t k = 0; k < nb; ++k) {
                const double jk = w * row[np + k];
                if (jk == 0) continue;
                gb_[static_cast<int>(k)] += jk * r;
                for (std::size_t l = k; l < nb; ++l) a_(static_cast<int>(k), static_cast<int>(l)) += jk * row[np + l];
            }
        }
        for (std::size_t k = 0; k < np; ++k)
            for (std::size_t l = 0; l < k; ++l) c_[f](static_cast<int>(k), static_cast<int>(l)) = c_[f](static_cast<int>(l), static_cast<int>(k));
    }

    void add_body_prior(const body_proportions& b, std::size_t nb) noexcept {
        for (std::size_t k = 0; k < nb; ++k)
            for (std::size_t l = 0; l < k; ++l) a_(static_cast<int>(k), static_cast<int>(l)) = a_(static_cast<int>(l), static_cast<int>(k));
        if (nb == 0) return;
        const auto& ranges = opt_.body_prior;
        const auto a = b.as_array();
        for (std::size_t k = 0; k < nb; ++k) {
            const std::size_t i = opt_.body_parameters[k];
            const double sd = std::max(ranges[i].sd, 1e-9);
            a_(static_cast<int>(k), static_cast<int>(k)) += opt_.body_prior_weight / (sd * sd);
            gb_[static_cast<int>(k)] += opt_.body_prior_weight * (a[i] - ranges[i].mean) / (sd * sd);
        }
    }

    /// Damped normal equations: eliminate every frame's pose block, solve the body block, back-substitute.
    bool solve(std::size_t nf, std::size_t np, std::size_t nb, double mu) noexcept {
        mat_bb s = a_;
        vec_b rhs = -gb_;
        for (std::size_t k = 0; k < nb; ++k) s(static_cast<int>(k), static_cast<int>(k)) *= 1.0 + mu;
        for (std::size_t k = 0; k < nb; ++k) s(static_cast<int>(k), static_cast<int>(k)) += 1e-9;
        for (std::size_t f = 0; f < nf; ++f) {
            mat_pp c = c_[f];
            for (std::size_t k = 0; k < np; ++k) c(static_cast<int>(k), static_cast<int>(k)) = c(static_cast<int>(k), static_cast<int>(k)) * (1.0 + mu) + 1e-9;
            llt_[f].compute(c);
            if (llt_[f].info() != Eigen::Success) return false;
            if (nb == 0) continue;
            // s -= B C^-1 B^T, rhs -= B C^-1 (-g_p)
            const mat_bp cinv_bt_t = llt_[f].solve(bp_[f].transpose()).transpose(); // B C^-1
            s.noalias() -= cinv_bt_t * bp_[f].transpose();
            rhs.noalias() += cinv_bt_t * gp_[f];
        }
        if (nb > 0) {
            Eigen::LLT<mat_bb> sl(s);
            if (sl.info() != Eigen::Success) return false;
            db_ = sl.solve(rhs);
        } else {
            db_.setZero(0);
        }
        for (std::size_t f = 0; f < nf; ++f) {
            vec_p r = -gp_[f];
            if (nb > 0) r.noalias() -= bp_[f].transpose() * db_;
            const vec_p d = llt_[f].solve(r);
            for (std::size_t k = 0; k < np; ++k) dx_[f][k] = d[static_cast<int>(k)];
        }
        return true;
    }

    void apply_body_step(body_proportions& b, std::size_t nb) const noexcept {
        if (nb == 0) return;
        const auto& ranges = opt_.body_prior;
        auto a = b.as_array();
        for (std::size_t k = 0; k < nb; ++k) {
            const std::size_t i = opt_.body_parameters[k];
            a[i] = std::clamp(a[i] + db_[static_cast<int>(k)], ranges[i].min, ranges[i].max);
        }
        // Gauge: a uniform change of every length is invisible (the image scale absorbs it), and
        // make_body_dimensions reads lengths relative to their K sum.  Bring the FITTED lengths back to
        // a K sum of 1, so the ones not fitted (pelvis height, chest drop) keep their meaning; the
        // trial's cost is evaluated after this projection.
        b = body_proportions::from_array(a);
        const double sum = b.kinematic_sum();
        if (sum > 0) {
            for (std::size_t k = 0; k < nb; ++k) {
                const std::size_t i = opt_.body_parameters[k];
                const auto bp = static_cast<body_proportion>(i);
                if (!is_girth(bp) && bp != body_proportion::stature && bp != body_proportion::foot_pitch) a[i] /= sum;
            }
            b = body_proportions::from_array(a);
        }
    }

    silhouette_fit_options opt_{};
    std::size_t evaluations_ = 0;
    body_outline outline_{};
    body_pose_frames fk_{};       ///< residuals()' last forward kinematics
    body_pose_frames base_fk_{};  ///< the linearisation point's (cache_base)
    body_outline base_outline_{};
    std::array<part_outline, body_part_count> moved_outline_{};
    std::size_t n_obs_ = 0;
    std::array<float, MaxObserved> obs_x_{}, obs_y_{};
    std::array<float, MaxObserved * body_part_count> part_sd_{};
    std::array<float, max_residuals> r0_{}, r1_{}, w0_{}, w1_{};
    std::array<float, max_residuals * max_columns> jac_{};
    std::array<mat_pp, MaxFrames> c_{};
    std::array<mat_bp, MaxFrames> bp_{};
    std::array<vec_p, MaxFrames> gp_{};
    std::array<Eigen::LLT<mat_pp>, MaxFrames> llt_{};
    std::array<std::array<double, MaxPose>, MaxFrames> dx_{};
    std::array<pose_vector, MaxFrames> trial_{};
    mat_bb a_{};
    vec_b gb_{}, db_{};
};

} // namespace silo
