// silo/body/rotation_maps.hpp - the rotation parameterisations of the body model.
//
// What: the three joint types of pose_parameters.hpp, as maps between angles
//   and rotation matrices, and back:
//   * swing: an exponential-map rotation vector w perpendicular to a rest
//     direction r; it turns r by |w| about w/|w|.  Two parameters, smooth
//     everywhere except at |w| = pi, where r would point to -r; every joint
//     keeps that point outside its range of motion (paper §2.4: splines
//     between close poses misbehave near a singularity);
//   * twist: a rotation by an angle about an axis (circular, no singularity);
//   * hinge: a twist about a fixed axis.
//   A 3-parameter joint is R = exp([w]x) * rot(r, twist): first twist about the
//   rest direction, then swing it to its new direction.
// Input -> output: Eigen fixed-size vectors and matrices in, out.
// Complexity: O(1).  Memory: no allocation.  Errors: none; inputs at a
//   singularity give a finite, documented answer (see swing_vector).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace silo {

/// Angle wrapped into (-pi, pi].
inline double wrap_angle(double a) noexcept {
    constexpr double two_pi = 2.0 * std::numbers::pi;
    a = std::fmod(a, two_pi);
    if (a > std::numbers::pi) a -= two_pi;
    if (a <= -std::numbers::pi) a += two_pi;
    return a;
}

/// The angle a + 2 pi k nearest to `reference` (to keep a circular parameter continuous in time).
inline double nearest_turn(double a, double reference) noexcept {
    return reference + wrap_angle(a - reference);
}

/// Rotation by `angle` (radians) about the unit vector `axis`.
inline Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle) noexcept {
    return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

/// Exponential map: rotation by |w| about w / |w| (the identity for w = 0).
inline Eigen::Matrix3d exp_map(const Eigen::Vector3d& w) noexcept {
    const double a = w.norm();
    if (a < 1e-15) return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

/// Swing vector of the shortest rotation taking unit vector `from` to unit vector `to`:
/// w = angle * (from x to) / |from x to|, perpendicular to both, |w| in [0, pi].
/// At the singularity (to = -from) the direction of w is not defined: it is then
/// `fallback_axis` made perpendicular to `from` (any choice is a rotation by pi).
inline Eigen::Vector3d swing_vector(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                    const Eigen::Vector3d& fallback_axis) noexcept {
    const Eigen::Vector3d c = from.cross(to);
    const double s = c.norm();
    const double d = from.dot(to);
    const double angle = std::atan2(s, d);
    if (s > 1e-12) return c * (angle / s);
    if (d > 0) return Eigen::Vector3d::Zero();
    Eigen::Vector3d axis = fallback_axis - from * from.dot(fallback_axis);
    if (axis.norm() < 1e-12) axis = from.unitOrthogonal();
    return axis.normalized() * std::numbers::pi;
}

/// Twist of R about unit axis r: the angle t in (-pi, pi] with R = S * rot(r, t),
/// where S is the swing taking r to R r (the swing-twist decomposition).
inline double twist_angle(const Eigen::Matrix3d& r_mat, const Eigen::Vector3d& r) noexcept {
    const Eigen::Quaterniond q(r_mat);
    const double along = q.vec().dot(r);
    // WHY the quaternion form: it is stable for every swing except exactly pi.
    return wrap_angle(2.0 * std::atan2(along, q.w()));
}

/// Signed angle from unit vector a to unit vector b about unit axis n (a, b taken in
/// the plane perpendicular to n).
inline double signed_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& n) noexcept {
    return std::atan2(n.dot(a.cross(b)), a.dot(b));
}

/// The component of v perpendicular to unit n, normalised; `fallback` (already unit and
/// perpendicular to n) when v is (nearly) parallel to n.
inline Eigen::Vector3d perpendicular_unit(const Eigen::Vector3d& v, const Eigen::Vector3d& n,
                                          const Eigen::Vector3d& fallback) noexcept {
    const Eigen::Vector3d p = v - n * n.dot(v);
    const double len = p.norm();
    if (!(len > 1e-12)) return fallback;
    return p / len;
}

/// The rotation taking orthonormal pair (r, h) to orthonormal pair (d, a).
inline Eigen::Matrix3d rotation_between_frames(const Eigen::Vector3d& r, const Eigen::Vector3d& h,
                                               const Eigen::Vector3d& d, const Eigen::Vector3d& a) noexcept {
    Eigen::Matrix3d from, to;
    from.col(0) = r;
    from.col(1) = h;
    from.col(2) = r.cross(h);
    to.col(0) = d;
    to.col(1) = a;
    to.col(2) = d.cross(a);
    return to * from.transpose();
}

} // namespace silo
