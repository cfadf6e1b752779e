// silo/pipeline/fit_track.hpp - the batch pipeline's fit pass: calibrate the performer's body on
// the frames the chain matched best, then lay every tracked frame's pose onto its mask with that
// body (silo/track/body_calibration.hpp, silo/track/silhouette_fit.hpp).
//
// The chained poses are library poses placed by their bounding boxes on the
// standard figure; this pass (before smoothing) turns them into poses of the
// performer's own body that fit the silhouettes, each kept near its chained pose
// by the fit's priors.  Observations are built one frame at a time (the
// calibration frames are kept together), so memory does not grow with the clip.
#pragma once

#include "silo/body/body_proportions.hpp"
#include "silo/track/body_calibration.hpp"
#include "silo/track/silhouette_fit.hpp"
#include "silo/track/viterbi.hpp"

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

namespace silo::pipeline {

struct fit_track_options {
    bool calibrate = true;                 ///< fit the body (else keep `body` as given)
    bool fit_frames = true;                ///< fit every tracked frame's pose with the body
    bool replace = false;                  ///< start each frame's fit from its box placement with the body
    std::size_t calibration_frames = 12;
    body_calibration_options calibration{};
    silhouette_fit_options frame_fit = frame_fit_options(); ///< pose_parameters empty: all of them
};

struct fit_track_report {
    body_proportions body{};
    fit_report calibration{};
    std::size_t calibration_frames = 0;
    std::vector<std::size_t> calibration_frame_list;
    double zeta_before = 0, zeta_after = 0; ///< mean over fitted frames (outline zeta, pixels)
    std::size_t fitted_frames = 0, evaluations = 0;
    double seconds_calibration = 0, seconds_frames = 0;
};

/// @param[in,out] poses  n x 38 (skipped frames filled); fitted poses out
/// @param[in] path       the chain's states (viterbi_skipped: not tracked; left alone)
/// @param[in] zeta       the chosen candidates' zeta, per frame
/// @param[in] mask_of    the mask of frame f
/// @param[in,out] body   start body in, fitted body out
inline bool fit_track(std::vector<double>& poses, std::span<const std::int32_t> path, std::span<const float> zeta,
                      int width, int height, const std::function<mask_view(std::size_t)>& mask_of,
                      const fit_track_options& o, body_proportions& body, fit_track_report& rep) {
    using clock = std::chrono::steady_clock;
    constexpr std::size_t d = pose_parameter_count;
    constexpr std::size_t max_calib = 16;
    const std::size_t n = path.size();
    const std::size_t max_roi = std::size_t(width) * std::size_t(height);
    std::vector<std::byte> scratch(refinement_observe_workspace_bytes(width, height));
    auto fitter = std::make_unique<silhouette_fit<max_calib>>();
    auto pose_at = [&](std::size_t f) {
        pose_vector q;
        for (std::size_t j = 0; j < d; ++j) q[int(j)] = poses[f * d + j];
        return q;
    };
    auto touches_edge = [&](mask_view m) {
        for (int x = 0; x < m.width; ++x)
            if (m.at(x, 0) || m.at(x, m.height - 1)) return true;
        for (int y = 0; y < m.height; ++y)
            if (m.at(0, y) || m.at(m.width - 1, y)) return true;
        return false;
    };
    rep = {};
    auto t0 = clock::now();
    if (o.calibrate) {
        std::vector<bool> usable_v(n, false);
        for (std::size_t f = 0; f < n; ++f) {
            if (path[f] == viterbi_skipped) continue;
            const mask_view m = mask_of(f);
            usable_v[f] = !m.empty() && !touches_edge(m);
        }
        std::unique_ptr<bool[]> usable(new bool[n]);
        for (std::size_t f = 0; f < n; ++f) usable[f] = usable_v[f];
        std::vector<std::size_t> chosen(std::min(o.calibration_frames, max_calib)), tmp(n);
        const std::size_t k = select_calibration_frames(zeta, std::span<const bool>(usable.get(), n), chosen, tmp);
        chosen.resize(k);
        std::vector<std::vector<std::byte>> store(k, std::vector<std::byte>(refinement_observation_bytes(max_roi)));
        std::vector<refinement_observation> obs(k);
        std::vector<fit_frame> frames(k);
        std::size_t used = 0;
        for (std::size_t i = 0; i < k; ++i) {
            if (!observe_for_refinement(mask_of(chosen[i]), store[i], scratch, max_roi, obs[i])) continue;
            frames[used].obs = &obs[i];
            frames[used].pose = frames[used].prior = pose_at(chosen[i]);
            chosen[used] = chosen[i];
            ++used;
        }
        chosen.resize(used);
        frames.resize(used);
        if (used > 0) {
            rep.calibration = calibrate_body(*fitter, body, frames, o.calibration);
            for (std::size_t i = 0; i < used; ++i)
                for (std::size_t j = 0; j < d; ++j) poses[chosen[i] * d + j] = frames[i].pose[int(j)];
        }
        rep.calibration_frames = used;
        rep.calibration_frame_list = chosen;
    }
    rep.body = body;
    rep.seconds_calibration = std::chrono::duration<double>(clock::now() - t0).count();
    t0 = clock::now();
    if (o.fit_frames) {
        std::vector<std::byte> store(refinement_observation_bytes(max_roi));
        silhouette_fit_options fo = o.frame_fit;
        if (fo.pose_parameters.empty()) fo.pose_parameters = all_pose_parameters;
        fo.body_parameters = {};
        double zb = 0, za = 0;
        for (std::size_t f = 0; f < n; ++f) {
            if (path[f] == viterbi_skipped) continue;
            refinement_observation ob;
            if (!observe_for_refinement(mask_of(f), store, scratch, max_roi, ob)) continue;
            fit_frame fr;
            fr.obs = &ob;
            fr.pose = pose_at(f);
            if (o.replace) place_by_box(make_body_dimensions(body), fr.pose, ob);
            fr.prior = fr.pose;
            const fit_report r = fitter->fit(body, std::span<fit_frame>(&fr, 1), fo);
            if (r.status != fit_status::ok) continue;
            for (std::size_t j = 0; j < d; ++j) poses[f * d + j] = fr.pose[int(j)];
            zb += r.zeta_before;
            za += r.zeta_after;
            rep.evaluations += r.evaluations;
            ++rep.fitted_frames;
        }
        rep.zeta_before = rep.fitted_frames ? zb / double(rep.fitted_frames) : 0;
        rep.zeta_after = rep.fitted_frames ? za / double(rep.fitted_frames) : 0;
    }
    rep.seconds_frames = std::chrono::duration<double>(clock::now() - t0).count();
    return true;
}

} // namespace silo::pipeline
