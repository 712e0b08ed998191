#pragma once
// Rolling resistance as a spring-dashpot-slider on the rolling displacement (LAMMPS' `rolling
// sds`; Luding 2008; the rolling velocity of Wang et al., Particuology 23, 49, 2015, Eq. 31):
//   v_roll = R_e (w_i - w_j) z x n,   psi += v_roll dt (in the tangent plane, as the tangential
//   spring's xi),   F_r = -k_r psi - gamma_r v_roll,  capped by mu_r |F_n| (psi then reset as xi),
//   torque on i: R_e n x F_r, on j: minus that.
// The rolling "force" is not applied to the centres: only its torque acts. Between two grains
// rolling on each other without slip (w_i R_i = -w_j R_j for equal radii) v_roll is not zero;
// it vanishes only when they turn together, so a grain rolling on a floor feels it.
#include "contact/tangential_spring.h"
#include "contact/vec2.h"

namespace silo {

struct RollingResult {
  double torque;      // on grain i (on j: minus this)
  Vec2 displacement;  // psi after this step
};

inline RollingResult rolling_resistance(Vec2 psi, Vec2 n, double roll_rate, double effective_radius, double stiffness,
                                        double damping, double cap, double dt, bool advance) {
  const Vec2 v_roll = perp(effective_radius * roll_rate, n);
  const TangentialSpringResult s = tangential_spring(psi, n, v_roll, stiffness, damping, cap, dt, advance);
  return {effective_radius * cross(n, s.force), s.displacement};
}

}  // namespace silo
