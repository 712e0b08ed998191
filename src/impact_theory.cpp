#include "src/impact_theory.h"

#include <cmath>
#include <numbers>

#include "src/time_step.h"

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
  // Within a step, either the cap holds (u changes by mu |F_n| h / m_t toward 0, never past it)
  // or the dashpot does (u decays exactly as exp(-gamma_t h / m_t)): an exact update per regime.
  for (int k = 0; k < kSteps && u != 0; ++k) {
    const double cap = p.friction * std::fabs(o.force((k + 0.5) * h));
    const double sign = u > 0 ? 1 : -1;
    if (gamma_t * std::fabs(u) > cap) {
      const double next = u - sign * cap * h / slip_mass;
      u = (next > 0) == (u > 0) ? std::max(std::fabs(next), gamma_t > 0 ? cap / gamma_t : 0.0) * sign : 0.0;
    } else {
      r.slid_throughout = false;
      u *= std::exp(-gamma_t * h / slip_mass);
    }
  }
  r.slip_after = u;
  r.tangential_impulse = slip_mass * (u - u_t0);
  return r;
}

}  // namespace silo
