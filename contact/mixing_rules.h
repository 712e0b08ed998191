#pragma once
// The contact of two grains of different species, from each species' material, by the mixing
// rules of LAMMPS' pair granular (its doc page, "Mixing"): the geometric mean sqrt(a b) of every
// coefficient, except where a Young's modulus gives the stiffness:
//   Hertz-material: k_n = 4/3 E_eff,  1/E_eff = (1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b,
//   Mindlin:        k_t = 8 G_eff,    1/G_eff = (2 - nu_a)/G_a + (2 - nu_b)/G_b,  G = E / (2 (1 + nu)).
// Both reduce to one species' own values (k_n = 4/3 E / (2 (1 - nu^2)), k_t = 8 G / (2 (2 - nu)))
// when a = b. The sub-models (normal, tangential, rolling) are the scene's, the same for all pairs.
#include <cmath>

#include "contact/contact_params.h"

namespace silo {

// One species' material: its contact with a grain of its own kind, and where its stiffnesses
// come from.
struct SpeciesMaterial {
  ContactParams contact;
  double youngs_modulus = 0;  // 0: k_n given directly (then mixed geometrically)
  double poisson_ratio = 0.3;
  bool tangential_from_modulus = false;  // mindlin's k_t derived from E, nu (then mixed as G_eff)
};

inline double geometric_mean(double a, double b) { return a == b ? a : std::sqrt(a * b); }

inline ContactParams mixed_contact(const SpeciesMaterial& a, const SpeciesMaterial& b) {
  ContactParams p = a.contact;  // the sub-models
  const ContactParams &pa = a.contact, &pb = b.contact;
  if (a.youngs_modulus > 0 && b.youngs_modulus > 0) {
    const double nu_a = a.poisson_ratio, nu_b = b.poisson_ratio;
    p.stiffness = 4.0 / 3.0 / ((1 - nu_a * nu_a) / a.youngs_modulus + (1 - nu_b * nu_b) / b.youngs_modulus);
  } else {
    p.stiffness = geometric_mean(pa.stiffness, pb.stiffness);
  }
  if (a.tangential_from_modulus && b.tangential_from_modulus) {
    const double g_a = a.youngs_modulus / (2 * (1 + a.poisson_ratio)), g_b = b.youngs_modulus / (2 * (1 + b.poisson_ratio));
    p.tangential_stiffness = 8 / ((2 - a.poisson_ratio) / g_a + (2 - b.poisson_ratio) / g_b);
  } else {
    p.tangential_stiffness = geometric_mean(pa.tangential_stiffness, pb.tangential_stiffness);
  }
  p.restitution = geometric_mean(pa.restitution, pb.restitution);
  p.friction = geometric_mean(pa.friction, pb.friction);
  p.tangential_damping_ratio = geometric_mean(pa.tangential_damping_ratio, pb.tangential_damping_ratio);
  p.surface_energy = geometric_mean(pa.surface_energy, pb.surface_energy);
  p.rolling_stiffness = geometric_mean(pa.rolling_stiffness, pb.rolling_stiffness);
  p.rolling_damping = geometric_mean(pa.rolling_damping, pb.rolling_damping);
  p.rolling_friction = geometric_mean(pa.rolling_friction, pb.rolling_friction);
  return p;
}

}  // namespace silo
