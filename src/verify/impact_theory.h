#pragma once
// The analytic answers of this contact law for an isolated impact, the reference the
// verification experiments are checked against (scenarios/verification/, docs/USER_GUIDE.md).
//
// Normal: the overlap of a damped linear oscillator, m_e delta'' = -k delta - gamma_n delta',
// delta(0) = 0, delta'(0) = v_n, is delta = (v_n / w_d) exp(-zeta w t) sin(w_d t); the contact
// lasts t_c = pi / w_d and the rebound speed is e_n v_n (Eq. 4 makes it so). The paper's F_n is
// not clipped: near the end of a contact it pulls, and |F_n| integrates to a little more than
// the normal impulse m_e v_n (1 + e_n).
// Tangential: the slip u_t at the contact point obeys u_t' = -(1 / m_t) min(mu |F_n(t)|,
// gamma_t |u_t|) sign(u_t) with 1 / m_t = 1/m_i + 1/m_j + R_i^2/I_i + R_j^2/I_j = 3 / m_e for
// discs (a wall: 1 / m_i + R_i^2 / I_i = 3 / m_i). Sliding throughout (large incidence), the
// tangential impulse is mu integral |F_n| dt; otherwise the dashpot takes over once
// gamma_t |u_t| < mu |F_n|. The reference integrates this along the exact normal motion.
#include "contact/linear_spring_dashpot.h"

namespace silo {

struct NormalImpact {
  double contact_time = 0;          // pi / w_d
  double restitution = 0;           // -delta'(t_c) / v_n
  double normal_impulse = 0;        // integral of F_n (repulsive positive) = m_e v_n (1 + e_n)
  double absolute_normal_impulse = 0;  // integral of |F_n|: what the Coulomb cap sees
  double peak_overlap = 0;
};

NormalImpact normal_impact(const ContactParams& p, double effective_mass, double v_n);

struct TangentialImpact {
  double slip_after = 0;          // u_t at the end of the contact
  double tangential_impulse = 0;  // on grain i, along the initial slip (negative: opposes it)
  bool slid_throughout = false;   // the Coulomb cap held for the whole contact
};

// Slip u_t0 at the start; the slip's effective mass m_t (m_e / 3 for discs).
TangentialImpact tangential_impact(const ContactParams& p, double effective_mass, double v_n, double u_t0,
                                   double slip_mass);

}  // namespace silo
