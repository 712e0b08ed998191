#include "src/verify/impact_theory.h"

#include <cmath>
#include <numbers>

#include "src/core/time_step.h"

namespace silo {
namespace {

constexpr int kSteps = 200000;  // quadrature steps over one contact: errors ~1e-10 relative

struct Oscillator {
  double w, zeta, wd, k, gamma, v_n;
  double overlap(double t) const { return v_n / wd * std::exp(-zeta * w * t) * std::sin(wd * t); }
  double rate(double t) const {
    return v_n * std::exp(-zeta * w * t) * (std::cos(wd * t) - zeta * w / wd * std::sin(wd * t));
  }
  double force(double t) const { return k * overlap(t) + gamma * rate(t); }  // repulsive positive
};

Oscillator oscillator(const ContactParams& p, double m_e, double v_n) {
  Oscillator o;
  o.k = p.stiffness;
  o.w = std::sqrt(p.stiffness / m_e);
  o.zeta = damping_ratio(p.restitution);
  o.wd = o.w * std::sqrt(1 - o.zeta * o.zeta);
  o.gamma = normal_damping(p.stiffness, m_e, p.restitution);
  o.v_n = v_n;
  return o;
}

}  // namespace

NormalImpact normal_impact(const ContactParams& p, double m_e, double v_n) {
  const Oscillator o = oscillator(p, m_e, v_n);
  NormalImpact r;
  r.contact_time = std::numbers::pi / o.wd;
  r.restitution = -o.rate(r.contact_time) / v_n;
  const double h = r.contact_time / kSteps;
  for (int k = 0; k < kSteps; ++k) {  // midpoint rule
    const double f = o.force((k + 0.5) * h);
    r.normal_impulse += f * h;
    r.absolute_normal_impulse += std::fabs(f) * h;
    r.peak_overlap = std::max(r.peak_overlap, o.overlap((k + 0.5) * h));
  }
  return r;
}

TangentialImpact tangential_impact(const ContactParams& p, double m_e, double v_n, double u_t0, double slip_mass) {
  const Oscillator o = oscillator(p, m_e, v_n);
  const double gamma_t = p.tangential_damping_ratio * o.gamma;
  const double t_c = std::numbers::pi / o.wd;
  const double h = t_c / kSteps;
  TangentialImpact r;
  r.slid_throughout = u_t0 != 0;  // no slip, nothing slides
  double u = u_t0;
  // Exact within each step, with the cap frozen at its midpoint value: while gamma_t |u| > cap
  // the slip falls linearly at cap / m_t until gamma_t |u| = cap; from there the dashpot holds
  // and it decays as exp(-gamma_t t / m_t).
  for (int k = 0; k < kSteps && u != 0; ++k) {
    const double cap = p.friction * std::fabs(o.force((k + 0.5) * h));
    const double sign = u > 0 ? 1 : -1;
    double a = std::fabs(u), left = h;
    if (gamma_t * a > cap) {
      const double boundary = gamma_t > 0 ? cap / gamma_t : 0.0;
      const double tau = cap > 0 ? (a - boundary) * slip_mass / cap : 1e300;  // time to reach it
      if (tau >= left) {
        a -= cap * left / slip_mass;
        left = 0;
      } else {
        a = boundary;
        left -= tau;
      }
    }
    if (left > 0) {  // the dashpot held for part of this step
      r.slid_throughout = false;
      a *= std::exp(-gamma_t * left / slip_mass);
    }
    u = sign * a;
  }
  r.slip_after = u;
  r.tangential_impulse = slip_mass * (u - u_t0);
  return r;
}

}  // namespace silo
