// silo/track/track_candidate.hpp - one candidate pose of one frame, and the
// motion difference between two candidates (paper §2.3, Eq. 4).
//
// What:
//   * track_candidate: a library view, optionally its kinetic jump, and the
//     image mapping that lays the view's silhouette onto the observed one
//     (scale from the bounding-box heights, translation from their centres);
//     candidate_pose() turns it into a full camera-relative pose_vector
//     (torso yaw relative to a front camera, image_tx/ty/scale in pixels).
//   * part_motion_state: what Delta needs of a pose - the centre of each of the
//     15 parts in image pixels (x right, y down, depth away) and its rotation.
//   * motion_difference: Delta(1) = sum_j w_j (|dx_j| + rho_j s |dphi_j|), with
//     w_j = M_j / M (mass fraction) and rho_j = sqrt(I_j / M_j) the part's radius
//     of gyration across its axis, so the rotation term is M_j rho_j |dphi| =
//     I_j |dphi| / rho_j: Eq. 4's I_j |dphi_j| expressed as an equivalent
//     displacement, in pixels like zeta.  |dphi| is the chord 2 sin(dphi / 2)
//     = sqrt(3 - trace(Ra^T Rb)), equal to the angle to first order and free of
//     acos (the chain evaluates it n^2 x 15 times per frame).
// Input -> output: library + view -> pose; pose -> state; two states -> cost.
// Memory: none.  Errors: none.
#pragma once

#include "silo/body/anthropometry.hpp"
#include "silo/body/body_model.hpp"
#include "silo/body/mirror_pose.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/body/rotation_maps.hpp"
#include "silo/features/silhouette_descriptor.hpp"
#include "silo/library/pose_library.hpp"

#include <array>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace silo {

/// A candidate: library view + jump flag + image mapping (16 bytes + its cost).
struct track_candidate {
    std::uint32_t view = 0;  ///< library view index
    std::uint8_t jump = 0;   ///< 1: the kinetic jump of the view's pose (same silhouette)
    std::uint8_t pad = 0;
    std::uint16_t chamfer = 0; ///< the lookup's one-way chamfer sum (lookup_hit::chamfer): a later pass can rank the hit again
    float scale = 0;         ///< pixels per model metre
    float tx = 0, ty = 0;    ///< image position of the pelvis, pixels
    float zeta = 0;          ///< silhouette mismatch, pixels (Eq. 3)
};

/// Lay view `v` onto an observed silhouette frame: the mapping that puts the view's bounding box on it.
inline track_candidate place_view(const pose_library_view& lib, std::uint32_t v, const silhouette_frame& obs) noexcept {
    const silhouette_descriptor& d = lib.views()[v];
    track_candidate c;
    c.view = v;
    const double h_m = std::max(1.0, static_cast<double>(d.height)) / 1000.0;
    const double s = obs.height / h_m;
    c.scale = static_cast<float>(s);
    c.tx = static_cast<float>(obs.centre_x - s * static_cast<double>(d.centre_x) / 1000.0);
    c.ty = static_cast<float>(obs.centre_y - s * static_cast<double>(d.centre_y) / 1000.0);
    return c;
}

/// The camera-relative pose of a candidate.  The library's views are parallel views at azimuth A of
/// the pose with yaw 0; seen by a front camera that is the pose turned by -A.
/// (Views at a non-zero elevation are treated as level: the pose vector has no camera pitch.)
inline pose_vector candidate_pose(const pose_library_view& lib, const track_candidate& c) noexcept {
    const pose_record& r = lib.poses()[lib.pose_of_view(c.view)];
    const view_direction& dir = lib.directions()[c.view % lib.views_per_pose()];
    pose_vector q;
    for (int i = 0; i < static_cast<int>(pose_parameter_count); ++i) q[i] = static_cast<double>(r.parameters[i]);
    q[index(pose_parameter::torso_yaw)] = wrap_angle(q[index(pose_parameter::torso_yaw)] - static_cast<double>(dir.azimuth));
    if (c.jump) q = kinetic_jump(q);
    q[index(pose_parameter::image_tx)] = c.tx;
    q[index(pose_parameter::image_ty)] = c.ty;
    q[index(pose_parameter::image_scale)] = c.scale;
    return q;
}

/// Lanes of the per-part arrays below: the 15 parts padded to 16, so the inner loops of Delta run
/// over whole SIMD registers (the chain evaluates Delta for every pair of candidates, K^2 a frame,
/// and with parts innermost in AoS order it was a quarter of the tracker's time).  Padding lanes hold
/// zero weight, zero offset and the identity rotation, so they add exactly nothing.
inline constexpr std::size_t motion_lanes = 16;
static_assert(body_part_count <= motion_lanes);

/// Per-part weights of Delta: mass fraction and radius of gyration (metres); padding lanes 0.
struct motion_weights {
    std::array<float, motion_lanes> mass_fraction{};
    std::array<float, motion_lanes> gyration_m{};
};

inline motion_weights standard_motion_weights(double stature = 1.75, double body_mass = 73.0) noexcept {
    motion_weights w;
    double total = 0;
    for (std::size_t j = 0; j < body_part_count; ++j) total += part_mass(static_cast<body_part>(j), body_mass);
    for (std::size_t j = 0; j < body_part_count; ++j) {
        const auto p = static_cast<body_part>(j);
        const double m = part_mass(p, body_mass);
        w.mass_fraction[j] = static_cast<float>(m / total);
        w.gyration_m[j] = static_cast<float>(std::sqrt(scalar_moment(p, body_mass, stature) / m));
    }
    return w;
}

/// What Delta needs of one pose, part-innermost (structure of arrays, motion_lanes per row).
struct part_motion_state {
    alignas(64) float centre[3][motion_lanes];   ///< part centre x, y, z: image pixels (x right, y down, depth away)
    alignas(64) float rotation[9][motion_lanes]; ///< part orientation, row-major element k of part j at [k][j]
    alignas(64) float weighted[3][2 * motion_lanes]; ///< w_j x (centre, distal end) in pixels: Delta(2)'s points, [axis][2j + e]
    float scale;                                 ///< pixels per metre
};

inline void compute_motion_state(const body_dimensions& dims, const pose_vector& q, part_motion_state& out,
                                 const motion_weights& w = standard_motion_weights()) noexcept {
    body_pose_frames f;
    forward_kinematics(dims, q, f);
    const double s = q[index(pose_parameter::image_scale)];
    const double tx = q[index(pose_parameter::image_tx)], ty = q[index(pose_parameter::image_ty)];
    for (std::size_t j = body_part_count; j < motion_lanes; ++j) { // padding: adds nothing
        for (int k = 0; k < 3; ++k) out.centre[k][j] = 0.0f;
        for (int k = 0; k < 9; ++k) out.rotation[k][j] = (k % 4 == 0) ? 1.0f : 0.0f;
        for (int k = 0; k < 3; ++k) out.weighted[k][2 * j] = out.weighted[k][2 * j + 1] = 0.0f;
    }
    for (std::size_t j = 0; j < body_part_count; ++j) {
        const Eigen::Vector3d c = 0.5 * (f.proximal[j] + f.distal[j]);
        out.centre[0][j] = static_cast<float>(tx + s * c.x());
        out.centre[1][j] = static_cast<float>(ty - s * c.y());
        out.centre[2][j] = static_cast<float>(-s * c.z());
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) out.rotation[r * 3 + k][j] = static_cast<float>(f.rotation[j](r, k));
        const Eigen::Vector3d& e = f.distal[j];
        const float wj = w.mass_fraction[j];
        for (int k = 0; k < 3; ++k) out.weighted[k][2 * j] = wj * out.centre[k][j];
        out.weighted[0][2 * j + 1] = wj * static_cast<float>(tx + s * e.x());
        out.weighted[1][2 * j + 1] = wj * static_cast<float>(ty - s * e.y());
        out.weighted[2][2 * j + 1] = wj * static_cast<float>(-s * e.z());
    }
    out.scale = static_cast<float>(s);
}

/// Delta(1) of Eq. 4 in pixels (see the header comment).  Four parts at a time with SSE (every
/// x86-64 has it): compilers do not vectorise std::sqrt on their own (errno), and the chain calls
/// this K^2 times a frame.  Other targets run the same arithmetic one lane at a time.
inline float motion_difference(const part_motion_state& a, const part_motion_state& b, const motion_weights& w) noexcept {
    const float s = 0.5f * (a.scale + b.scale);
#if defined(__SSE2__)
    __m128 acc = _mm_setzero_ps();
    const __m128 three = _mm_set1_ps(3.0f), zero = _mm_setzero_ps(), sv = _mm_set1_ps(s);
    for (std::size_t j = 0; j < motion_lanes; j += 4) {
        const __m128 dx = _mm_sub_ps(_mm_load_ps(&a.centre[0][j]), _mm_load_ps(&b.centre[0][j]));
        const __m128 dy = _mm_sub_ps(_mm_load_ps(&a.centre[1][j]), _mm_load_ps(&b.centre[1][j]));
        const __m128 dz = _mm_sub_ps(_mm_load_ps(&a.centre[2][j]), _mm_load_ps(&b.centre[2][j]));
        const __m128 dist = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz)));
        __m128 tr = zero;
        for (int k = 0; k < 9; ++k) tr = _mm_add_ps(tr, _mm_mul_ps(_mm_load_ps(&a.rotation[k][j]), _mm_load_ps(&b.rotation[k][j])));
        const __m128 chord = _mm_sqrt_ps(_mm_max_ps(zero, _mm_sub_ps(three, tr)));
        const __m128 g = _mm_mul_ps(_mm_loadu_ps(&w.gyration_m[j]), sv);
        acc = _mm_add_ps(acc, _mm_mul_ps(_mm_loadu_ps(&w.mass_fraction[j]), _mm_add_ps(dist, _mm_mul_ps(g, chord))));
    }
    alignas(16) float lane[4];
    _mm_store_ps(lane, acc);
    return (lane[0] + lane[1]) + (lane[2] + lane[3]);
#else
    float lane[4] = {0, 0, 0, 0};
    for (std::size_t j = 0; j < motion_lanes; ++j) {
        const float dx = a.centre[0][j] - b.centre[0][j], dy = a.centre[1][j] - b.centre[1][j],
                    dz = a.centre[2][j] - b.centre[2][j];
        float tr = 0;
        for (int k = 0; k < 9; ++k) tr += a.rotation[k][j] * b.rotation[k][j]; // trace(Ra^T Rb)
        const float chord = std::sqrt(std::max(0.0f, 3.0f - tr));
        lane[j % 4] += w.mass_fraction[j] * (std::sqrt(dx * dx + dy * dy + dz * dz) + w.gyration_m[j] * s * chord);
    }
    return (lane[0] + lane[1]) + (lane[2] + lane[3]);
#endif
}

/// Delta(2) of Eq. 5 in pixels: the change of velocity over frames h -> a -> b of every part's
/// centre and distal end (the two points carry its translation and rotation), mass weighted:
/// sum_j w_j (|c_b - 2 c_a + c_h| + |e_b - 2 e_a + e_h|).  The second-order chain calls it K^3
/// times a frame; SSE as motion_difference.
inline float motion_acceleration(const part_motion_state& h, const part_motion_state& a, const part_motion_state& b) noexcept {
#if defined(__SSE2__)
    __m128 acc = _mm_setzero_ps();
    const __m128 two = _mm_set1_ps(2.0f);
    for (std::size_t p = 0; p < 2 * motion_lanes; p += 4) {
        __m128 d2 = _mm_setzero_ps();
        for (int k = 0; k < 3; ++k) {
            const __m128 v = _mm_add_ps(_mm_sub_ps(_mm_load_ps(&b.weighted[k][p]), _mm_mul_ps(two, _mm_load_ps(&a.weighted[k][p]))),
                                        _mm_load_ps(&h.weighted[k][p]));
            d2 = _mm_add_ps(d2, _mm_mul_ps(v, v));
        }
        acc = _mm_add_ps(acc, _mm_sqrt_ps(d2));
    }
    alignas(16) float lane[4];
    _mm_store_ps(lane, acc);
    return (lane[0] + lane[1]) + (lane[2] + lane[3]);
#else
    float lane[4] = {0, 0, 0, 0};
    for (std::size_t p = 0; p < 2 * motion_lanes; ++p) {
        const float x = b.weighted[0][p] - 2.0f * a.weighted[0][p] + h.weighted[0][p];
        const float y = b.weighted[1][p] - 2.0f * a.weighted[1][p] + h.weighted[1][p];
        const float z = b.weighted[2][p] - 2.0f * a.weighted[2][p] + h.weighted[2][p];
        lane[p % 4] += std::sqrt(x * x + y * y + z * z);
    }
    return (lane[0] + lane[1]) + (lane[2] + lane[3]);
#endif
}

} // namespace silo
