// The time-step bounds of src/core/time_step.h are the real ones: an isolated contact integrated just
// below its bound stays bounded and just above it diverges, for the normal spring-dashpot (light
// and heavy damping) and for the tangential dashpot; the accuracy bound delivers the restitution
// it promises; and the scenario loader refuses, or warns, with the bound in the message.
#include <cmath>

#include <doctest/doctest.h>

#include "src/sim/scenario.h"
#include "src/sim/stability_monitor.h"
#include "src/core/time_step.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;
using namespace silo::test;

namespace {

// A disc released from twice its equilibrium overlap on a wall, under gravity 1: the largest
// distance from equilibrium over the last quarter of `steps`, relative to the initial one.
double normal_amplitude_growth(double restitution, double dt_over_bound, long steps) {
  ContactParams p;
  p.restitution = restitution;
  const double r = 0.5, m = disc_mass(1, r);
  const double dt = dt_over_bound * isolated_contact_stability_bound(p, m);
  const double y_eq = r - m / p.stiffness;  // k delta = m g
  const double a0 = m / p.stiffness;
  auto b = native({{0, y_eq - a0, 0, 0, 0, r}}, p, 1, dt, {{{-5, 0}, {5, 0}}});
  double late = 0;
  for (long k = 0; k < steps; ++k) {
    b->advance(1);
    if (k > 3 * steps / 4) late = std::max(late, std::fabs(b->state().y[0] - y_eq));
  }
  return late / a0;
}

}  // namespace

TEST_CASE("normal_contact_is_stable_just_below_its_bound_and_diverges_just_above") {
  for (double e : {1.0, 0.9, 0.05}) {
    CAPTURE(e);
    // Below: bounded (e = 1) or decayed to ~1e-10. Above: grows until the disc hops off the wall
    // (measured: x3e6 for e = 0.9 and 1; slower, x2.2, for e = 0.05, whose unstable root is
    // barely outside the unit circle at 2% above the bound).
    CHECK(normal_amplitude_growth(e, 0.98, 4000) < 1.01);
    CHECK(normal_amplitude_growth(e, 1.02, 4000) > 2);
  }
}

TEST_CASE("heavy_damping_lowers_the_bound_as_derived") {
  // w dt < 2 (sqrt(1 + zeta^2) - zeta): 2 without damping, about 1.05 at e = 0.05.
  ContactParams p;
  p.restitution = 1;
  const double m_e = 0.4, w = std::sqrt(p.stiffness / m_e);
  CHECK(isolated_contact_stability_bound(p, m_e) * w == doctest::Approx(2));
  p.restitution = 0.05;
  CHECK(isolated_contact_stability_bound(p, m_e) * w == doctest::Approx(1.0502).epsilon(1e-3));
}

TEST_CASE("tangential_dashpot_is_stable_just_below_its_bound_and_chatters_just_above") {
  // A spinning disc pressed on a wall (gravity 10), friction high enough that the Coulomb cap is
  // far: the sliding velocity u = v_x + r w relaxes at rate 3 gamma_t / m, so dt < 2 m / (3 gamma_t).
  ContactParams p;
  p.friction = 1e3;
  p.tangential_damping_ratio = 10;  // makes this bound tighter than the normal one
  const double r = 0.5, m = disc_mass(1, r), g = 10;
  const double gamma_t = p.tangential_damping_ratio * normal_damping(p.stiffness, m, p.restitution);
  const double bound = 2 * m / (3 * gamma_t);
  REQUIRE(bound < isolated_contact_stability_bound(p, m));
  for (double f : {0.98, 1.02}) {
    CAPTURE(f);
    auto b = native({{0, r - m * g / p.stiffness, 0, 0, 0.2 / r, r}}, p, g, f * bound, {{{-5, 0}, {5, 0}}});
    b->advance(3000);
    // The tangential force (the full-step velocity hides the half-step chatter that drives it).
    const double cap = p.friction * m * g, force = std::fabs(b->force_x()[0]);
    if (f < 1) CHECK(force < 1e-6 * cap);
    else CHECK(force > 0.5 * cap);  // grew from 0.2 gamma_t until the distant Coulomb cap held it
  }
}

TEST_CASE("the_accuracy_bound_keeps_the_restitution_within_one_and_a_half_percent") {
  // At dt = t_c / kMinStepsPerContact, over 40 phases of the contact onset (e = 0.9).
  ContactParams p;
  const double m = disc_mass(1, 0.5), t_c = contact_duration(p, m / 2), dt = t_c / kMinStepsPerContact, v = 0.5;
  double worst = 0;
  for (int k = 0; k < 40; ++k) {
    const double gap = 0.01 + 2 * v * dt * k / 40;
    auto b = native({{-0.5 - gap / 2, 0, v, 0, 0, 0.5}, {0.5 + gap / 2, 0, -v, 0, 0, 0.5}}, p, 0, dt);
    b->advance(static_cast<long>((0.05 + 3 * t_c) / dt));
    const GrainState& s = b->state();
    const double e = (s.vx[index_of(s, 1)] - s.vx[index_of(s, 0)]) / (2 * v);
    worst = std::max(worst, std::fabs(e - p.restitution) / p.restitution);
  }
  MESSAGE("worst relative restitution error at " << kMinStepsPerContact << " steps per contact: " << worst);
  CHECK(worst < 0.015);
}

TEST_CASE("loader_refuses_dt_above_the_bound_naming_what_limits_it") {
  // e = 0.05 at the paper's dt: the tangential dashpot, not the spring, sets the bound.
  CHECK_THROWS_WITH_AS(parse_scenario(R"({"contact": {"restitution": 0.05}})", "x.json"),
                       doctest::Contains("tangential dashpot"), ScenarioError);
  CHECK_THROWS_WITH_AS(parse_scenario("{}", "x.json", {"time.dt=7e-4"}), doctest::Contains("stability bound"), ScenarioError);
  const Scenario paper = parse_scenario("{}", "x.json");
  CHECK(paper.warnings.empty());  // the paper's dt = 1e-4 is inside both bounds
  const Scenario coarse = parse_scenario("{}", "x.json", {"time.dt=3e-4"});
  REQUIRE(coarse.warnings.size() == 1);
  CHECK(coarse.warnings[0].find("fewer than 15") != std::string::npos);
}

TEST_CASE("loader_refuses_a_step_that_lets_the_fastest_grain_tunnel") {
  // Soft contacts make a large dt stable, but a grain falling the silo's height would move more
  // than a tenth of its radius per step.
  CHECK_THROWS_WITH_AS(parse_scenario("{}", "x.json", {"contact.stiffness=100", "time.dt=5e-3"}),
                       doctest::Contains("smallest radii per step"), ScenarioError);
  const Scenario s = parse_scenario("{}", "x.json");
  CHECK(s.largest_speed * s.time.dt < kMaxStepTravel * 0.45);
}

TEST_SUITE_END();
