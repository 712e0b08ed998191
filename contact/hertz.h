#pragma once
// Hertz's normal force between two discs' curved surfaces, and DMT adhesion on top of it.
//   F_n = k_n a delta,  a = sqrt(R_e delta) (the contact radius), R_e = R_i R_j / (R_i + R_j)
// (Hertz 1882; LAMMPS' `hertz`; `hertz/material` gives k_n = 4/3 E_eff, contact/material_law.h).
//   DMT (Derjaguin, Muller & Toporov 1975): F_n = k_n a delta - 4 pi w R_e, a constant pull of the
//   surface energy w while the grains touch (LAMMPS' `dmt`).
// Positive F_n is repulsive. Units: k_n force per length^2, w force per length.
#include <cmath>
#include <numbers>

namespace silo {

struct HertzForce {
  double elastic;    // k_n a delta (- the DMT pull)
  double stiffness;  // dF/d(delta) / 1.5 = k_n a: what the damping and the time step scale with
  double radius;     // a, the contact radius
};

inline HertzForce hertz_force(double stiffness, double effective_radius, double overlap) {
  const double a = std::sqrt(effective_radius * overlap);
  return {stiffness * a * overlap, stiffness * a, a};
}

// DMT's pull-off force: the adhesion of surface energy w at the effective radius.
inline double dmt_pull_off(double surface_energy, double effective_radius) {
  return 4 * std::numbers::pi * surface_energy * effective_radius;
}

// Elastic energy of a Hertz contact: the integral of k_n sqrt(R_e x) x dx, 2/5 k_n sqrt(R_e) delta^(5/2).
inline double hertz_energy(double stiffness, double effective_radius, double overlap) {
  return 0.4 * stiffness * std::sqrt(effective_radius * overlap) * overlap * overlap;
}

// The elastic normal impact (no damping) of two discs at relative speed v, from energy
// conservation: largest overlap delta_max = (5 m_e v^2 / (4 k_n sqrt(R_e)))^(2/5), largest force
// k_n sqrt(R_e) delta_max^(3/2), and duration 2.9432 delta_max / v (Johnson, Contact Mechanics,
// Sec. 11.4: t = 2 (delta_max / v) int_0^1 dx / sqrt(1 - x^(5/2)) = 2.9432752 delta_max / v).
struct HertzImpact {
  double max_overlap, max_force, duration;
};
inline HertzImpact hertz_impact(double stiffness, double effective_radius, double effective_mass, double speed) {
  const double k = stiffness * std::sqrt(effective_radius);
  const double d = std::pow(1.25 * effective_mass * speed * speed / k, 0.4);
  return {d, k * std::pow(d, 1.5), 2.9432752 * d / speed};
}

}  // namespace silo
