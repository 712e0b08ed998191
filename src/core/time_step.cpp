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

void add_bounds(std::vector<Candidate>& out, const ContactParams& p, double m_e, const std::string& pair) {
  const double omega = std::sqrt(p.stiffness / m_e);
  const double zeta = damping_ratio(p.restitution);
  out.push_back({oscillator_bound(kPackingModeFactor * omega, kPackingModeFactor * zeta),
                 "normal spring and dashpot, " + pair + " in a packing"});
  const double gamma_t = p.tangential_damping_ratio * normal_damping(p.stiffness, m_e, p.restitution);
  const double rate = kPackingSpinFactor * 3 * gamma_t / m_e;  // sliding-velocity relaxation
  if (rate > 0 && p.friction > 0) out.push_back({2 / rate, "tangential dashpot, " + pair + " in a packing"});
}

}  // namespace

double damping_ratio(double restitution) {
  const double l = std::log(restitution);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double isolated_contact_stability_bound(const ContactParams& p, double effective_mass) {
  return oscillator_bound(std::sqrt(p.stiffness / effective_mass), damping_ratio(p.restitution));
}

TimeStepBounds time_step_bounds(const ContactParams& grain, const ContactParams& wall, double lightest_mass) {
  TimeStepBounds b;
  b.contact_duration_pair = contact_duration(grain, lightest_mass / 2);
  b.contact_duration_wall = contact_duration(wall, lightest_mass);
  std::vector<Candidate> c;
  add_bounds(c, grain, lightest_mass / 2, "two lightest grains");
  add_bounds(c, wall, lightest_mass, "lightest grain on a wall");
  const auto tightest = std::min_element(c.begin(), c.end(), [](const auto& a, const auto& z) { return a.dt < z.dt; });
  b.stability = tightest->dt;
  b.stability_limited_by = tightest->what;
  b.accuracy = b.shortest_contact() / kMinStepsPerContact;
  return b;
}

}  // namespace silo
