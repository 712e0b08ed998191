// The soft-sphere step's deterministic errors converge as the contact is resolved: one step's
// error falls as dt^3 where contacts persist, the trajectory error against dt / 16 at least as dt
// (a contact that begins inside a step costs O(dt)), the elastic packing's energy drift falls, the restitution error's envelope
// falls; and two copies one grain apart by 1e-12 d part within a few time units, which is
// why members agree only statistically.
#include <algorithm>
#include <cmath>
#include <map>

#include <doctest/doctest.h>

#include "src/verify/convergence.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;

TEST_CASE("the_steps_deterministic_errors_converge_with_steps_per_contact_and_copies_diverge") {
  ConvergenceOptions o;  // the paper's law: k_n 1e6, e_n 0.9, mu 0.4
  const auto points = convergence_study(o);
  std::map<std::string, std::map<double, double>> e;
  double divergence = NAN;
  for (const auto& p : points) {
    if (p.metric == "divergence time") divergence = p.error;
    else e[p.metric][p.steps_per_contact] = p.error;
    MESSAGE(p.metric << " at " << p.steps_per_contact << " steps per contact: " << p.error);
  }
  const auto& traj = e["trajectory error"];
  for (auto [a, b] : {std::pair{5.0, 10.0}, {10.0, 20.0}, {20.0, 40.0}, {40.0, 80.0}}) {
    CAPTURE(a);
    CHECK(traj.at(b) < traj.at(a) / 1.6);  // at least first order: halving dt at least 1.6x smaller
  }
  // One step in a packing whose contacts persist: velocity-Verlet's local error, third order.
  const auto& step = e["step error"];
  for (auto [a, b] : {std::pair{5.0, 10.0}, {10.0, 20.0}, {20.0, 40.0}, {40.0, 80.0}}) {
    CAPTURE(a);
    CHECK(step.at(b) < step.at(a) / 6);  // 8 for dt^3
  }
  const auto& drift = e["energy drift"];
  CHECK(drift.at(80) < drift.at(10) / 20);
  CHECK(drift.at(15) < 0.005);  // the scenario's resolution: under 0.5% of m g d per grain in 2 time units
  const auto& rest = e["restitution"];
  const double coarse = std::max({rest.at(5), rest.at(10), rest.at(15)}), fine = std::max(rest.at(40), rest.at(80));
  CHECK(fine < coarse / 4);
  CHECK(divergence > 0);
  CHECK(divergence < 20);
}

TEST_SUITE_END();
