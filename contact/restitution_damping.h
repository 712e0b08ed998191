#pragma once
// The normal dashpot that gives a contact a chosen restitution e_n, for each normal law:
//   gamma_n = alpha(e_n) sqrt(m_e k),  k = k_n (linear) or k_n a (Hertz, a the contact radius).
// Linear (the paper's Eq. 4): alpha = 2 |ln e| / sqrt(pi^2 + ln^2 e), exactly.
// Hertz: this is Tsuji's damping (Tsuji, Tanaka & Ishida, Powder Technol. 71, 239, 1992; LAMMPS'
// `damping tsuji`): the dashpot grows as delta^(1/4), so that e_n does not depend on the impact
// speed. In the units x = L xi, t = T tau that scale the impact away, the contact is
//   xi'' = -xi^(3/2) - alpha xi^(1/4) xi',  xi(0) = 0, xi'(0) = 1,  e_n = -xi'(end),
// which holds for every speed, mass and stiffness: alpha(e) is found once, by integrating this and
// bisecting. (LAMMPS maps e to alpha by Tsuji's polynomial fit instead, within about 1% of this.)
#include <cmath>
#include <numbers>

namespace silo {

inline double linear_damping_factor(double restitution) {
  const double l = std::log(restitution);
  return 2.0 * std::fabs(l) / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

// The restitution of the scaled Hertz-Tsuji contact with factor alpha (RK4 in tau; the contact
// ends where xi returns to 0, found by linear interpolation within the last step).
inline double hertz_restitution(double alpha) {
  auto accel = [alpha](double xi, double v) {
    const double s = xi > 0 ? xi : 0;
    return -s * std::sqrt(s) - alpha * std::sqrt(std::sqrt(s)) * v;
  };
  const double h = 2e-4;
  double xi = 0, v = 1;
  for (int step = 0; step < 1000000; ++step) {
    const double k1x = v, k1v = accel(xi, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(xi + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(xi + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = accel(xi + h * k3x, v + h * k3v);
    const double xn = xi + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (step > 0 && xn <= 0) {
      const double f = xi / (xi - xn);  // where xi crosses 0 within the step
      return -(v + f * (vn - v));
    }
    if (vn >= 0 && v < 0) return 0;  // the overdamped contact stops inside: no rebound
    xi = xn, v = vn;
  }
  return 0;
}

// alpha for a Hertz contact of restitution e in (0, 1] (bisection on the monotone e(alpha)).
inline double hertz_damping_factor(double restitution) {
  if (restitution >= 1) return 0;
  double lo = 0, hi = 1;
  while (hertz_restitution(hi) > restitution) hi *= 2;
  for (int k = 0; k < 60 && hi - lo > 1e-12 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (hertz_restitution(mid) > restitution ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace silo
