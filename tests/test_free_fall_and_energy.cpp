// Free fall, and energy conservation without dissipation.
#include <cmath>

#include <doctest/doctest.h>

#include "src/core/random.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;
using namespace silo::test;

TEST_CASE("free_fall_follows_y0_minus_half_g_t_squared") {
  // Velocity-Verlet is exact for a constant force: only round-off remains, which after n steps
  // is bounded by about n machine epsilons relative (1e5 steps: 2e-11; checked at 1e-10).
  ContactParams p;
  auto b = native({{0, 100, 0.3, 1.5, 2.0, 0.5}}, p, 1.0, 1e-4);
  for (int k = 1; k <= 10; ++k) {
    b->advance(10000);
    const double t = k * 1.0;
    CHECK(b->state().y[0] == doctest::Approx(100 + 1.5 * t - 0.5 * t * t).epsilon(1e-10));
    CHECK(b->state().vy[0] == doctest::Approx(1.5 - t).epsilon(1e-10));
    CHECK(b->state().x[0] == doctest::Approx(0.3 * t).epsilon(1e-10));
    CHECK(b->state().omega[0] == 2.0);  // no torque, no change
  }
}

namespace {

double total_energy(const GrainState& s, const ContactParams& p, double g, double half_width) {
  double e = 0;
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i) {
    e += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + s.mass[i] * g * s.y[i];
    e += 0.5 * (0.5 * s.mass[i] * s.radius[i] * s.radius[i]) * s.omega[i] * s.omega[i];
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d = s.radius[i] + s.radius[j] - std::hypot(s.x[j] - s.x[i], s.y[j] - s.y[i]);
      if (d > 0) e += 0.5 * p.stiffness * d * d;
    }
    for (double overlap : {s.radius[i] - s.y[i], s.radius[i] - (s.x[i] + half_width), s.radius[i] - (half_width - s.x[i])})
      if (overlap > 0) e += 0.5 * p.stiffness * overlap * overlap;
  }
  return e;
}

}  // namespace

TEST_CASE("energy_is_conserved_without_damping_or_friction") {
  // restitution 1 (gamma_n = 0) and friction 0: a conservative system. 200 discs bounce in a
  // box under gravity for 20 time units (thousands of collisions). Velocity-Verlet conserves a
  // shadow energy: the error stays bounded, O((omega dt)^2) per contact, and does not drift.
  ContactParams p;
  p.restitution = 1;
  p.friction = 0;
  const double half_width = 5, g = 1, dt = 1e-4;
  Rng rng(3);
  std::vector<Disc> discs;
  for (int row = 0; row < 20; ++row)
    for (int col = 0; col < 10; ++col)
      discs.push_back({-4.5 + col, 0.6 + 1.2 * row, rng.uniform(-1, 1), rng.uniform(-1, 1), 0, 0.45 + 0.05 * rng.uniform()});
  const std::vector<WallSegment> box = {{{-half_width, 0}, {half_width, 0}},
                                        {{-half_width, 0}, {-half_width, 100}},
                                        {{half_width, 0}, {half_width, 100}}};
  auto b = native(discs, p, g, dt, box);
  const double e0 = total_energy(b->state(), p, g, half_width);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    b->advance(1000);
    worst = std::max(worst, std::fabs(total_energy(b->state(), p, g, half_width) - e0) / e0);
  }
  MESSAGE("largest relative energy error over 2e5 steps: " << worst);
  CHECK(worst < 1e-3);
}

TEST_SUITE_END();
