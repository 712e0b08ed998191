#pragma once
// The paper's contact law (Bhateja & Jain 2021, Sec. II, Eqs. 1-4): a linear normal spring with a
// normal dashpot, and a tangential dashpot capped by Coulomb friction; no tangential spring.
// Units: everything nondimensional in the mean diameter d, the density rho and gravity g.
//
// The law is a pure function of the pair state. Both backends and the walls call it unchanged:
// a wall is a partner of infinite mass (effective mass m_e = m_i) that does not move or spin.
#include <cmath>
#include <numbers>

#include "contact/contact_params.h"
#include "contact/vec2.h"

namespace silo {

// Eq. (4): gamma_n = 2 sqrt(k_n m_e (ln e_n)^2 / (pi^2 + (ln e_n)^2)).
inline double normal_damping(double stiffness, double effective_mass, double restitution) {
  const double l = std::log(restitution);
  return 2.0 * std::sqrt(stiffness * effective_mass * l * l / (std::numbers::pi * std::numbers::pi + l * l));
}

// Eq. (4) factored so that a force loop pays one sqrt(m_e) per pair: gamma_n = c * sqrt(m_e).
inline double normal_damping_per_sqrt_mass(double stiffness, double restitution) {
  return normal_damping(stiffness, 1.0, restitution);
}

struct ContactForce {
  Vec2 normal;      // F_n on grain i, Eq. (1)
  Vec2 tangential;  // F_t on grain i, Eq. (3)
};

// The law with its mass-independent constants precomputed once per material pair.
//
// Compile-time effects (the force loop is instantiated per active set, no per-pair branch on a
// switched-off effect): kDamping, the normal dashpot of Eq. (1); kFriction, the tangential force
// of Eq. (3). Off, a term is not computed at all; on with a zero coefficient (e_n = 1, mu = 0)
// it evaluates to exactly zero, so both give the same trajectory bit for bit (tested).
// In this law gamma_t = ratio x gamma_n, so there is no tangential force without normal damping.
template <bool kDamping = true, bool kFriction = true>
class LinearSpringDashpotT {
  static_assert(kDamping || !kFriction, "the tangential dashpot scales with the normal one (gamma_t = r gamma_n)");

 public:
  explicit LinearSpringDashpotT(const ContactParams& p)
      : stiffness_(p.stiffness),
        friction_(p.friction),
        tangential_ratio_(p.tangential_damping_ratio),
        damping_per_sqrt_mass_(normal_damping_per_sqrt_mass(p.stiffness, p.restitution)) {}

  // gamma_n of Eq. (4) for this effective mass (one sqrt per pair; constant for equal grains).
  double damping(double effective_mass) const {
    if constexpr (kDamping) return damping_per_sqrt_mass_ * std::sqrt(effective_mass);
    else return 0.0;
  }

  // overlap: delta = R_i + R_j - |r_ij| >= 0; n: unit vector from i towards j (or the wall point);
  // u_ij: velocity of i relative to j at the contact, u_i - u_j + (R_i w_i + R_j w_j) z x n;
  // effective_mass: m_i m_j / (m_i + m_j), or m_i against a wall.
  ContactForce evaluate(double overlap, Vec2 n, Vec2 u_ij, double effective_mass) const {
    return evaluate_with_damping(overlap, n, u_ij, damping(effective_mass));
  }

  // The same with gamma_n = damping(m_e) given (precomputed for monodisperse grains).
  ContactForce evaluate_with_damping(double overlap, Vec2 n, Vec2 u_ij, double gamma_n) const {
    // Eq. (1): F_n = -k_n delta n - gamma_n u_n. As in the paper it is not clipped at zero: at the
    // end of a contact the dashpot may pull slightly, which is what Eq. (4) assumes for e_n.
    double fn = -stiffness_ * overlap;
    double u_nn = 0;
    if constexpr (kDamping) {
      u_nn = dot(u_ij, n);
      fn -= gamma_n * u_nn;
    }
    if constexpr (kFriction) {
      const Vec2 u_t = u_ij - u_nn * n;
      // Eq. (3): F_t = -min(mu |F_n|, gamma_t |u_t|) t_hat, t_hat = u_t / |u_t|.
      const double gamma_t = tangential_ratio_ * gamma_n;
      const double cap = friction_ * std::fabs(fn);
      const double ut2 = dot(u_t, u_t);
      // F_t = -scale * u_t. Both candidates are computed and one is selected, with no branch: the
      // force loop then vectorises, and a random slip-or-stick branch is not mispredicted. Where
      // Coulomb is not selected ut2 may be 0 and the quotient inf or NaN; it is discarded.
      const double coulomb = cap / std::sqrt(ut2);
      const double scale = gamma_t * gamma_t * ut2 > cap * cap ? coulomb : gamma_t;
      return {fn * n, -scale * u_t};
    } else {
      return {fn * n, Vec2{0, 0}};
    }
  }

  double stiffness() const { return stiffness_; }
  double friction() const { return friction_; }

 private:
  double stiffness_;
  double friction_;
  double tangential_ratio_;
  double damping_per_sqrt_mass_;
};

// The paper's law with every term on.
using LinearSpringDashpot = LinearSpringDashpotT<true, true>;

// Contact duration of the damped linear oscillator: t_c = pi / sqrt(k/m_e - (gamma_n / 2 m_e)^2).
inline double contact_duration(const ContactParams& p, double effective_mass) {
  const double g = normal_damping(p.stiffness, effective_mass, p.restitution);
  const double w2 = p.stiffness / effective_mass - (g / (2 * effective_mass)) * (g / (2 * effective_mass));
  return std::numbers::pi / std::sqrt(w2);
}

}  // namespace silo
