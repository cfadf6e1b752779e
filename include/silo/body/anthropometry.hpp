// silo/body/anthropometry.hpp - mass and moment of inertia of every body part.
//
// What: per-part mass fractions, centre-of-mass positions and radii of gyration
//   from de Leva P. (1996), "Adjustments to Zatsiorsky-Seluyanov's segment
//   inertia parameters", J. Biomech. 29(9):1223-1230, Table 4, male column
//   (joint-centre endpoints; stature 1741 mm, mass 73.0 kg).  These are the M_j
//   and I_j of the motion-difference terms of the Markov chain (paper Eq. 4-5).
// Parts the table does not have: de Leva's head segment (VERT-CERV) is head and
//   neck together; it is split 85 : 15 between our head and neck (model choice),
//   the head keeps the VERT-MIDG radii and the neck is treated as a uniform
//   cylinder (radius 55 mm).  The trunk (CERV-MIDH) is our rigid torso.
// Input -> output: part, body mass (kg), stature (m) -> kg and kg m^2; the
//   segment lengths scale with stature as in de Leva's sample.
// Complexity: O(1).  Memory: constexpr tables.  Errors: none.
#pragma once

#include "silo/body/body_parts.hpp"

#include <Eigen/Core>

#include <array>
#include <cstddef>

namespace silo {

/// One row of the inertia table.
struct segment_inertia {
    double mass_fraction;  ///< of the whole body mass
    double length;         ///< segment length in de Leva's sample (m, stature 1.741 m)
    double com_fraction;   ///< centre of mass from the part's PROXIMAL end, fraction of `length`
    double r_sagittal;     ///< radius of gyration about the sagittal axis (fraction of `length`)
    double r_transverse;   ///< ... about the transverse (frontal) axis
    double r_longitudinal; ///< ... about the long axis
};

namespace detail {
inline constexpr double head_neck_mass = 0.0694;   // de Leva, VERT-CERV
inline constexpr double neck_share = 0.15;         // model choice (see header comment)
inline constexpr double neck_len = 0.40 * 0.2429;  // as in standard_body_dimensions
// Uniform cylinder, radius 55 mm: r_long = R / sqrt(2), r_trans = sqrt(R^2 / 4 + L^2 / 12).
inline constexpr double neck_r_long = 0.0389 / neck_len;
inline constexpr double neck_r_trans = 0.0394 / neck_len;
} // namespace detail

/// de Leva (1996) Table 4, male, in body_part order.  com_fraction is measured from
/// our proximal end: for the torso (de Leva origin CERV, at the top) and the head
/// (origin VERT) that is 1 - the table's value; for the foot the table's origin
/// (the heel) is kept, since our foot starts at the ankle instead.
inline constexpr std::array<segment_inertia, body_part_count> segment_inertia_table = {{
    {0.4346, 0.6033, 1.0 - 0.5138, 0.328, 0.306, 0.169},                       // torso: trunk CERV-MIDH
    {detail::head_neck_mass * detail::neck_share, detail::neck_len, 0.5, detail::neck_r_trans, detail::neck_r_trans,
     detail::neck_r_long},                                                     // neck: cylinder
    {detail::head_neck_mass * (1.0 - detail::neck_share), 0.2033, 1.0 - 0.5976, 0.362, 0.376, 0.312}, // head: VERT-MIDG
    {0.0271, 0.2817, 0.5772, 0.285, 0.269, 0.158},                             // upper arm SJC-EJC
    {0.0271, 0.2817, 0.5772, 0.285, 0.269, 0.158},
    {0.0162, 0.2689, 0.4574, 0.276, 0.265, 0.121},                             // forearm EJC-WJC
    {0.0162, 0.2689, 0.4574, 0.276, 0.265, 0.121},
    {0.0061, 0.0862, 0.7900, 0.628, 0.513, 0.401},                             // hand WJC-MET3
    {0.0061, 0.0862, 0.7900, 0.628, 0.513, 0.401},
    {0.1416, 0.4222, 0.4095, 0.329, 0.329, 0.149},                             // thigh HJC-KJC
    {0.1416, 0.4222, 0.4095, 0.329, 0.329, 0.149},
    {0.0433, 0.4340, 0.4459, 0.255, 0.249, 0.103},                             // shank KJC-LMAL
    {0.0433, 0.4340, 0.4459, 0.255, 0.249, 0.103},
    {0.0137, 0.2581, 0.4415, 0.257, 0.245, 0.124},                             // foot HEEL-TTIP
    {0.0137, 0.2581, 0.4415, 0.257, 0.245, 0.124},
}};

/// Mass of a part (kg) for a body of `body_mass` kg.
constexpr double part_mass(body_part p, double body_mass) noexcept {
    return segment_inertia_table[index(p)].mass_fraction * body_mass;
}

/// Principal moments of inertia about the part's centre of mass (kg m^2):
/// (sagittal, transverse, longitudinal) = m (r L)^2, with L scaled by stature / 1.741.
inline Eigen::Vector3d principal_moments(body_part p, double body_mass, double stature) noexcept {
    const segment_inertia& s = segment_inertia_table[index(p)];
    const double m = s.mass_fraction * body_mass;
    const double l = s.length * stature / 1.741;
    return {m * (s.r_sagittal * l) * (s.r_sagittal * l), m * (s.r_transverse * l) * (s.r_transverse * l),
            m * (s.r_longitudinal * l) * (s.r_longitudinal * l)};
}

/// One moment per part for the motion-difference term I_j |dphi_j| (Eq. 4): the
/// mean of the two moments about axes across the part.  WHY those two: the
/// rotations that change a silhouette most are swings, about axes across the part.
inline double scalar_moment(body_part p, double body_mass, double stature) noexcept {
    const Eigen::Vector3d i = principal_moments(p, body_mass, stature);
    return 0.5 * (i.x() + i.y());
}

} // namespace silo
