// silo/body/ortho_camera.hpp - the parallel (orthographic) view used to render
// library silhouettes and to report points in image pixels.
//
// World (model) frame: Y up; at zero yaw the body faces +Z and the performer's
// left is +X.  A view is set by azimuth A (about +Y) and elevation E: the
// camera sits in direction d = (sin A cos E, sin E, cos A cos E) from the
// figure and looks along -d.  So A = 0 shows the front, A = 90 deg the
// performer's left side (with the figure facing image-left), E > 0 looks down.
//
// Image coordinates follow points20.json: x to the right, y downwards, origin
// at the top-left CORNER of the top-left pixel (pixel (i, j) covers
// [i, i+1) x [j, j+1), its centre is (i + 0.5, j + 0.5)), and depth along the
// line of sight, positive away from the camera; all in pixels:
//     x = cx + scale * (right . p),  y = cy - scale * (up . p),  depth = -scale * (d . p)
// with right = (cos A, 0, -sin A) and up = (-sin A sin E, cos E, -cos A sin E).
// At A = 90 deg, right = (0, 0, -1): a figure walking towards +Z walks to image-left.
#pragma once

#include <Eigen/Core>

#include <cmath>

namespace silo {

struct ortho_camera {
    double azimuth = 0;   ///< radians, about +Y
    double elevation = 0; ///< radians, camera above the horizon when > 0
    double scale = 1;     ///< pixels per model unit
    double cx = 0, cy = 0; ///< image position of the world origin

    Eigen::Vector3d toward_camera() const noexcept {
        return {std::sin(azimuth) * std::cos(elevation), std::sin(elevation), std::cos(azimuth) * std::cos(elevation)};
    }
    Eigen::Vector3d right() const noexcept { return {std::cos(azimuth), 0.0, -std::sin(azimuth)}; }
    Eigen::Vector3d up() const noexcept {
        return {-std::sin(azimuth) * std::sin(elevation), std::cos(elevation), -std::cos(azimuth) * std::sin(elevation)};
    }

    /// Rows: image x direction, image y direction (down), depth direction (away from the camera),
    /// each scaled to pixels; project(p) = cx,cy,0 + M p.
    Eigen::Matrix3d projection_matrix() const noexcept {
        Eigen::Matrix3d m;
        m.row(0) = scale * right().transpose();
        m.row(1) = -scale * up().transpose();
        m.row(2) = -scale * toward_camera().transpose();
        return m;
    }

    /// Image x, y and depth (pixels) of a world point.
    Eigen::Vector3d project(const Eigen::Vector3d& p) const noexcept {
        Eigen::Vector3d q = projection_matrix() * p;
        q.x() += cx;
        q.y() += cy;
        return q;
    }
};

} // namespace silo
