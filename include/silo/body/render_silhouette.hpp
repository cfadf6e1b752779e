// silo/body/render_silhouette.hpp - draw body parts as a binary silhouette.
//
// What: each part is a smoothly varying extrusion between two ellipsoidal
//   endpoints with aligned axes (the paper's Fig. 2): its cross-section is an
//   ellipse whose semi-axes vary linearly from the first end to the second,
//   with half-ellipsoid caps.  It is drawn as the union of ellipsoids placed
//   along the part, close enough that the outline's scallops stay under 3% of
//   the radius; the parallel projection of an ellipsoid is an ellipse, filled
//   exactly by scanlines at pixel centres.
// Input -> output: parts in world (model) coordinates + an ortho_camera ->
//   255 where a pixel centre is inside the silhouette, in a caller-provided
//   mask; other pixels are left as they are (clear the mask first).
// Complexity: O(sum over ellipsoids of their projected height) row spans.
// Memory: no allocation; a few hundred bytes of stack.
// Errors: none; degenerate parts (zero length) draw as one ellipsoid, parts
//   with a zero radius draw nothing, out-of-image parts are clipped.
#pragma once

#include "silo/base/image_view.hpp"
#include "silo/body/ortho_camera.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

namespace silo {

/// One rigid part's shape in world coordinates.
struct part_shape {
    Eigen::Vector3d a = Eigen::Vector3d::Zero(); ///< first endpoint (e.g. the proximal joint)
    Eigen::Vector3d b = Eigen::Vector3d::Zero(); ///< second endpoint
    Eigen::Vector3d u = Eigen::Vector3d::UnitX(); ///< first cross-section axis, perpendicular to b - a
    double ra_u = 0, ra_v = 0; ///< cross-section semi-axes at a (along u and along (b - a) x u)
    double rb_u = 0, rb_v = 0; ///< at b
    double cap_a = 0, cap_b = 0; ///< semi-axis of the end caps along the part (0: as wide as the section)
};

namespace detail {

/// Fill the projection of one ellipsoid (centre c, orthonormal axes e0..e2, semi-axes r) into `out`.
inline void fill_ellipsoid(const Eigen::Matrix3d& proj_rot, double scale, const Eigen::Vector3d& c_img,
                           const Eigen::Matrix3d& axes, const Eigen::Vector3d& r, mutable_mask_view out,
                           std::uint8_t value) noexcept {
    if (!(r.minCoeff() > 0)) return;
    // Quadric in image coordinates (pixels): Q = R (sum e_i e_i^T / (s r_i)^2) R^T.
    const Eigen::Matrix3d ax = proj_rot * axes; // columns: axes in the image frame
    Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i) q += ax.col(i) * ax.col(i).transpose() / ((scale * r[i]) * (scale * r[i]));
    // Eliminate depth: the shadow of the ellipsoid is the Schur complement ellipse.
    const double qdd = q(2, 2);
    const double b00 = q(0, 0) - q(0, 2) * q(2, 0) / qdd;
    const double b01 = q(0, 1) - q(0, 2) * q(2, 1) / qdd;
    const double b11 = q(1, 1) - q(1, 2) * q(2, 1) / qdd;
    const double det = b00 * b11 - b01 * b01;
    if (!(det > 0) || !(b00 > 0)) return;
    const double half_h = std::sqrt(b00 / det);
    const int y0 = std::max(0, static_cast<int>(std::ceil(c_img.y() - half_h - 0.5)));
    const int y1 = std::min(out.height - 1, static_cast<int>(std::floor(c_img.y() + half_h - 0.5)));
    for (int y = y0; y <= y1; ++y) {
        const double dy = (y + 0.5) - c_img.y();
        const double disc = b01 * b01 * dy * dy - b00 * (b11 * dy * dy - 1.0);
        if (disc < 0) continue;
        const double sq = std::sqrt(disc);
        const double xa = c_img.x() + (-b01 * dy - sq) / b00;
        const double xb = c_img.x() + (-b01 * dy + sq) / b00;
        const int x0 = std::max(0, static_cast<int>(std::ceil(xa - 0.5)));
        const int x1 = std::min(out.width - 1, static_cast<int>(std::floor(xb - 0.5)));
        std::uint8_t* row = out.row(y);
        for (int x = x0; x <= x1; ++x) row[x] = value;
    }
}

} // namespace detail

/// Draw one part.  @param[in,out] out mask of the image size; pixels inside are set to `value`.
inline void render_part(const part_shape& p, const ortho_camera& cam, mutable_mask_view out,
                        std::uint8_t value = 255) noexcept {
    Eigen::Matrix3d rot; // rows: image x, image y (down), depth (unit length)
    rot.row(0) = cam.right().transpose();
    rot.row(1) = -cam.up().transpose();
    rot.row(2) = -cam.toward_camera().transpose();
    const Eigen::Vector3d ab = p.b - p.a;
    const double len = ab.norm();
    Eigen::Vector3d w = len > 1e-12 ? Eigen::Vector3d(ab / len) : Eigen::Vector3d::UnitY();
    // Make u exactly perpendicular to w (callers pass an approximately perpendicular axis).
    Eigen::Vector3d u = p.u - p.u.dot(w) * w;
    if (u.norm() < 1e-9) u = w.unitOrthogonal();
    u.normalize();
    const Eigen::Vector3d v = w.cross(u);
    Eigen::Matrix3d axes;
    axes.col(0) = u;
    axes.col(1) = v;
    axes.col(2) = w;
    const double r_min = std::max(1e-9, std::min({p.ra_u, p.ra_v, p.rb_u, p.rb_v}));
    if (!(std::min({p.ra_u, p.ra_v, p.rb_u, p.rb_v}) > 0)) return;
    // Spacing of at most half the smallest radius keeps scallops below 1 - sqrt(1 - 1/16) = 3% of it;
    // finer than a third of a pixel is pointless.  Very thin, long parts hit the step cap: their
    // ellipsoids are then stretched along the part (rw >= spacing) so the union never has gaps.
    const double spacing_wanted = std::max(0.5 * r_min, 1.0 / (3.0 * std::max(cam.scale, 1e-9)));
    const int steps = std::clamp(static_cast<int>(std::ceil(len / spacing_wanted)), 1, 1024);
    const double spacing = len / steps;
    for (int k = 0; k <= steps; ++k) {
        const double t = static_cast<double>(k) / steps;
        const Eigen::Vector3d c = p.a + t * ab;
        const double ru = p.ra_u + t * (p.rb_u - p.ra_u);
        const double rv = p.ra_v + t * (p.rb_v - p.ra_v);
        double rw = std::max(std::min(ru, rv), spacing); // interior: neighbours overlap
        if (k == 0 && p.cap_a > 0) rw = p.cap_a;
        if (k == steps && p.cap_b > 0) rw = p.cap_b;
        const Eigen::Vector3d c_img = cam.project(c);
        detail::fill_ellipsoid(rot, cam.scale, c_img, axes, Eigen::Vector3d(ru, rv, rw), out, value);
    }
}

/// Draw every part: the silhouette of the figure.
/// @param[in]     parts  #P part shapes in world coordinates
/// @param[in]     cam    the parallel view
/// @param[in,out] out    mask to draw into (not cleared here)
inline void render_silhouette(std::span<const part_shape> parts, const ortho_camera& cam, mutable_mask_view out,
                              std::uint8_t value = 255) noexcept {
    for (const part_shape& p : parts) render_part(p, cam, out, value);
}

} // namespace silo
