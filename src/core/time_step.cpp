#include "src/core/time_step.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace silo {
namespace {

// w dt < 2 (sqrt(1 + zeta^2) - zeta) for the oscillator (w, zeta).
double oscillator_bound(double omega, double zeta) { return 2 * (std::sqrt(1 + zeta * zeta) - zeta) / omega; }

struct Candidate {
  double dt;
  std::string what;
};

// A Hertz contact's deepest overlap in the scene, and its duration at the largest speed.
struct HertzReach {
  double overlap, duration;
};
HertzReach hertz_reach(const ContactParams& p, double m_e, double r_e, const SceneReach& reach) {
  const double k = p.stiffness * std::sqrt(r_e);
  const double pull = p.normal == NormalModel::dmt ? dmt_pull_off(p.surface_energy, r_e) : 0;
  const double statics = std::pow((reach.largest_load + pull) / k, 2.0 / 3.0);
  HertzReach h{statics, 0};
  if (reach.largest_speed > 0) {
    const HertzImpact i = hertz_impact(p.stiffness, r_e, m_e, reach.largest_speed);
    h.overlap = std::max(h.overlap, i.max_overlap), h.duration = i.duration;
  }
  if (!(h.duration > 0)) h.duration = std::numbers::pi / std::sqrt(1.5 * k * std::sqrt(std::max(h.overlap, 1e-300)) / m_e);
  return h;
}

// inv_inertia: 1/I_i + 1/I_j of the contact's grains (a wall does not spin).
void add_bounds(std::vector<Candidate>& out, const ContactParams& p, double m_e, const std::string& pair, double r_e,
                double inv_inertia, const SceneReach& reach) {
  double stiffness = p.stiffness, zeta = damping_ratio(p.restitution), contact_radius = 0;
  if (p.normal != NormalModel::linear) {
    // The tangent stiffness at the deepest overlap, and Tsuji's damping ratio alpha / (2 sqrt(1.5)).
    const double overlap = hertz_reach(p, m_e, r_e, reach).overlap;
    contact_radius = std::sqrt(r_e * overlap);
    stiffness = 1.5 * p.stiffness * contact_radius;
    zeta = (p.restitution >= 1 ? 0 : hertz_damping_factor(p.restitution)) / (2 * std::sqrt(1.5));
  }
  const double omega = std::sqrt(stiffness / m_e);
  out.push_back({oscillator_bound(kPackingModeFactor * omega, kPackingModeFactor * zeta),
                 "normal spring and dashpot, " + pair + " in a packing"});
  const double gamma_t = p.tangential_damping_ratio * normal_damping(p.stiffness, m_e, p.restitution);
  const double rate = kPackingSpinFactor * 3 * gamma_t / m_e;  // sliding-velocity relaxation
  if (rate > 0 && p.friction > 0) out.push_back({2 / rate, "tangential dashpot, " + pair + " in a packing"});
  if (p.tangential != TangentialModel::dashpot) {
    const double kt = p.tangential == TangentialModel::mindlin ? p.tangential_stiffness * contact_radius : p.tangential_stiffness;
    const double omega_t = std::sqrt(3 * kt / m_e);
    if (omega_t > 0)
      out.push_back({oscillator_bound(kPackingModeFactor * omega_t, 0.5 * rate / (kPackingSpinFactor * omega_t)),
                     "tangential spring, " + pair + " in a packing"});
  }
  if (p.rolling == RollingModel::sds && p.rolling_stiffness > 0) {
    const double omega_r = std::sqrt(p.rolling_stiffness * r_e * r_e * inv_inertia);
    const double zeta_r = p.rolling_damping * r_e * r_e * inv_inertia / (2 * omega_r);
    out.push_back({oscillator_bound(kPackingModeFactor * omega_r, kPackingModeFactor * zeta_r), "rolling spring, " + pair + " in a packing"});
  }
}

}  // namespace

double damping_ratio(double restitution) {
  const double l = std::log(restitution);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double isolated_contact_stability_bound(const ContactParams& p, double effective_mass) {
  return oscillator_bound(std::sqrt(p.stiffness / effective_mass), damping_ratio(p.restitution));
}

TimeStepBounds time_step_bounds(const ContactParams& grain, const ContactParams& wall, double lightest_mass,
                                const SceneReach& reach) {
  TimeStepBounds b;
  const double r = reach.smallest_radius;
  auto duration = [&](const ContactParams& p, double m_e, double r_e) {
    return p.normal == NormalModel::linear ? contact_duration(p, m_e) : hertz_reach(p, m_e, r_e, reach).duration;
  };
  b.contact_duration_pair = duration(grain, lightest_mass / 2, r / 2);
  b.contact_duration_wall = duration(wall, lightest_mass, r);
  std::vector<Candidate> c;
  const double inertia = lightest_mass * r * r / 2;  // I = m R^2 / 2
  add_bounds(c, grain, lightest_mass / 2, "two lightest grains", r / 2, 2 / inertia, reach);
  add_bounds(c, wall, lightest_mass, "lightest grain on a wall", r, 1 / inertia, reach);
  const auto tightest = std::min_element(c.begin(), c.end(), [](const auto& a, const auto& z) { return a.dt < z.dt; });
  b.stability = tightest->dt;
  b.stability_limited_by = tightest->what;
  b.accuracy = b.shortest_contact() / kMinStepsPerContact;
  return b;
}

}  // namespace silo
