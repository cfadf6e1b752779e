// tools/silo-track/tracker_feedback.hpp - silo-track --feedback: the tracker's silhouette of frame t
// becomes the segmentation prior of frame t+1 (segmentation_pipeline::set_prior).
//
// WHY a separate piece: the hook is all silo-track needs to feed its fit back, and keeping it here
// keeps main.cpp's change to two lines.  The silhouette is that of the frame's best candidate
// (smallest zeta; the chain has not decided the frame yet), rendered at its image mapping.
#pragma once

#include "silo/pipeline/segmentation.hpp"

#include "silo/body/body_dimensions.hpp"
#include "silo/io/overlay.hpp"
#include "silo/track/tracker.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace silo::cli {

/// What the feedback keeps between frames: the fitted silhouette's buffer and where the person was.
struct feedback_state {
    std::vector<std::uint8_t> fitted;
    double x[16] = {}, y[16] = {};
    std::size_t seen = 0;
};

/// After tracker.push() of frame f: if the person stands (their silhouette's centre has moved under
/// half a pixel a frame over the last 16 frames), render the best candidate and hand it to the
/// segmentation as the next frame's prior.  A walker's fit is a step behind and not used.
template <class Tracker>
void feed_back_silhouette(const Tracker& trk, std::size_t f, const silo::tracker_frame_report& report,
                          const silo::body_dimensions& dims, int width, int height, feedback_state& st,
                          silo::pipeline::segmentation_pipeline& seg) {
    if (report.status != silo::tracker_status::ok || report.candidates == 0) {
        st.seen = 0;
        return;
    }
    const std::size_t slot = st.seen % 16, oldest = (st.seen + 1) % 16;
    st.x[slot] = report.frame.centre_x;
    st.y[slot] = report.frame.centre_y;
    ++st.seen;
    if (st.seen < 16) return;
    const double dx = st.x[slot] - st.x[oldest], dy = st.y[slot] - st.y[oldest];
    if (dx * dx + dy * dy > 7.5 * 7.5) return;
    std::vector<std::uint8_t>& fitted = st.fitted;
    std::int32_t best = 0;
    for (std::uint32_t c = 1; c < report.candidates; ++c)
        if (trk.candidate(f, std::int32_t(c)).zeta < trk.candidate(f, best).zeta) best = std::int32_t(c);
    silo::io::pose_silhouette_mask(dims, trk.pose(f, best), width, height, fitted);
    seg.set_prior(silo::mask_view(fitted.data(), width, height));
}

} // namespace silo::cli
