// silo/track/nelder_mead.hpp - derivative-free minimisation by the
// Nelder-Mead simplex (the paper's refinement uses Matlab's fminsearch, §2.4).
//
// What: minimise f(x), x in R^n (n <= MaxDim), from x0 with per-coordinate
//   initial steps.  Standard coefficients (reflect 1, expand 2, contract 1/2,
//   shrink 1/2), as fminsearch.  The silhouette energy is piecewise constant
//   in the pose (pixels are discrete), so a gradient method would stall; the
//   simplex only compares values.
//   Stops after `max_evaluations`, or when the simplex's values differ by less
//   than `f_tolerance` (absolute) - the early cutoff that keeps a refined pose
//   near where it started (§2.4).
// Input -> output: x0, steps, f -> the best x found (written into x0) and its value.
// Memory: the simplex lives in the object ((MaxDim + 1) x MaxDim doubles plus
//   a few vectors), so the caller decides where; no allocation.
// Errors: none; n == 0 or n > MaxDim evaluates f(x0) once and returns.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <span>

namespace silo {

struct nelder_mead_options {
    std::size_t max_evaluations = 200; ///< budget of f calls (including the n + 1 of the start simplex)
    double f_tolerance = 1e-3;         ///< stop when max f - min f over the simplex falls below this
};

struct nelder_mead_result {
    double value = 0;                ///< f at the returned x
    double start_value = 0;          ///< f(x0)
    std::size_t evaluations = 0;     ///< f calls made
};

template <std::size_t MaxDim>
class nelder_mead {
public:
    /// Minimise f: double(std::span<const double> x).  @param[in,out] x  start in, best out
    /// @param[in] step  initial simplex edge per coordinate (0 keeps that coordinate fixed)
    template <class F>
    nelder_mead_result minimize(std::span<double> x, std::span<const double> step, F&& f,
                                const nelder_mead_options& o = {}) noexcept {
        nelder_mead_result r;
        const std::size_t n = x.size();
        r.value = r.start_value = f(std::span<const double>(x.data(), n));
        r.evaluations = 1;
        if (n == 0 || n > MaxDim || step.size() < n) return r;
        for (std::size_t j = 0; j < n; ++j) pts_[0][j] = x[j];
        val_[0] = r.value;
        for (std::size_t i = 1; i <= n; ++i) {
            for (std::size_t j = 0; j < n; ++j) pts_[i][j] = x[j];
            pts_[i][i - 1] += step[i - 1] != 0 ? step[i - 1] : 1e-12;
            val_[i] = eval(f, pts_[i].data(), n, r);
        }
        while (r.evaluations < o.max_evaluations) {
            // Order: best first, worst last (insertion sort; n is small).
            for (std::size_t i = 1; i <= n; ++i)
                for (std::size_t k = i; k > 0 && val_[k] < val_[k - 1]; --k) {
                    std::swap(val_[k], val_[k - 1]);
                    std::swap(pts_[k], pts_[k - 1]);
                }
            if (val_[n] - val_[0] < o.f_tolerance) break;
            // Centroid of all but the worst.
            for (std::size_t j = 0; j < n; ++j) {
                double s = 0;
                for (std::size_t i = 0; i < n; ++i) s += pts_[i][j];
                centroid_[j] = s / static_cast<double>(n);
            }
            auto along = [&](double t, std::array<double, MaxDim>& out) {
                for (std::size_t j = 0; j < n; ++j) out[j] = centroid_[j] + t * (pts_[n][j] - centroid_[j]);
            };
            along(-1.0, reflect_);
            const double fr = eval(f, reflect_.data(), n, r);
            if (fr < val_[0]) {
                along(-2.0, trial_);
                const double fe = eval(f, trial_.data(), n, r);
                if (fe < fr) accept(trial_, fe, n);
                else accept(reflect_, fr, n);
            } else if (fr < val_[n - 1]) {
                accept(reflect_, fr, n);
            } else {
                // Contract outside (towards the reflection) or inside (towards the worst).
                const bool outside = fr < val_[n];
                along(outside ? -0.5 : 0.5, trial_);
                const double fc = eval(f, trial_.data(), n, r);
                if (fc < (outside ? fr : val_[n])) {
                    accept(trial_, fc, n);
                } else {
                    for (std::size_t i = 1; i <= n && r.evaluations < o.max_evaluations; ++i) {
                        for (std::size_t j = 0; j < n; ++j) pts_[i][j] = pts_[0][j] + 0.5 * (pts_[i][j] - pts_[0][j]);
                        val_[i] = eval(f, pts_[i].data(), n, r);
                    }
                }
            }
        }
        std::size_t best = 0;
        for (std::size_t i = 1; i <= n; ++i)
            if (val_[i] < val_[best]) best = i;
        for (std::size_t j = 0; j < n; ++j) x[j] = pts_[best][j];
        r.value = val_[best];
        return r;
    }

private:
    template <class F>
    static double eval(F& f, const double* p, std::size_t n, nelder_mead_result& r) noexcept {
        ++r.evaluations;
        return f(std::span<const double>(p, n));
    }
    void accept(const std::array<double, MaxDim>& p, double v, std::size_t n) noexcept {
        for (std::size_t j = 0; j < n; ++j) pts_[n][j] = p[j];
        val_[n] = v;
    }

    std::array<std::array<double, MaxDim>, MaxDim + 1> pts_{};
    std::array<double, MaxDim + 1> val_{};
    std::array<double, MaxDim> centroid_{}, reflect_{}, trial_{};
};

} // namespace silo
