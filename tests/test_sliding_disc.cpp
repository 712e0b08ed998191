// A disc launched sliding on the base: Coulomb friction decelerates it at mu g and spins it up
// until it rolls, at 2/3 of its initial speed (I = m r^2 / 2: v_roll = v0 / (1 + I / (m r^2))).
#include <cmath>

#include <doctest/doctest.h>

#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;
using namespace silo::test;

TEST_CASE("sliding_disc_decelerates_at_mu_g_and_rolls_at_two_thirds_speed") {
  ContactParams p;  // paper values: mu = 0.4, e = 0.9, k = 1e6
  const double r = 0.5, g = 1, v0 = 1, dt = 1e-4;
  const double m = disc_mass(1, r);
  // Start resting at the static overlap m g / k so that no normal bounce disturbs the start.
  auto b = native({{0, r - m * g / p.stiffness, v0, 0, 0, r}}, p, g, dt, {{{-100, 0}, {100, 0}}});
  const double t_roll = v0 / (3 * p.friction * g);  // sliding ends: v0 - mu g t = -omega r = 2 mu g t
  // While sliding: v(t) = v0 - mu g t.
  const long half = static_cast<long>(0.5 * t_roll / dt);
  b->advance(half);
  CHECK(b->state().vx[0] == doctest::Approx(v0 - p.friction * g * static_cast<double>(half) * dt).epsilon(1e-3));
  CHECK(b->state().omega[0] * r == doctest::Approx(-2 * p.friction * g * static_cast<double>(half) * dt).epsilon(1e-3));
  // Long after: rolling without slip at 2/3 v0.
  b->advance(static_cast<long>(3 * t_roll / dt));
  const GrainState& s = b->state();
  CHECK(s.vx[0] == doctest::Approx(2.0 / 3.0 * v0).epsilon(1e-3));
  CHECK(s.vx[0] + s.omega[0] * r == doctest::Approx(0).epsilon(1e-6));  // contact point at rest
  CHECK(std::fabs(s.vy[0]) < 1e-6);  // still resting on the base
}

TEST_SUITE_END();
