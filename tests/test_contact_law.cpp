// The contact law alone, as a pure function (paper Eqs. 1-4).
#include <cmath>
#include <numbers>

#include <doctest/doctest.h>

#include "contact/linear_spring_dashpot.h"
#include "src/core/random.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

TEST_CASE("damping_coefficient_matches_paper_eq4") {
  // Eq. (4) written out for k_n = 1e6, m_e = 0.5, e_n = 0.9.
  const double l = std::log(0.9);
  const double expected = 2 * std::sqrt(1e6 * 0.5 * l * l / (std::numbers::pi * std::numbers::pi + l * l));
  CHECK(normal_damping(1e6, 0.5, 0.9) == doctest::Approx(expected).epsilon(1e-14));
  CHECK(normal_damping(1e6, 0.5, 1.0) == 0.0);
  // What Eq. (4) means: the damped oscillator m_e x'' + gamma x' + k x = 0 ends a half period
  // with velocity ratio exp(-pi zeta / sqrt(1 - zeta^2)), zeta = gamma / (2 sqrt(k m_e)).
  for (double e : {0.05, 0.3, 0.9, 0.99}) {
    const double zeta = normal_damping(1e6, 0.7, e) / (2 * std::sqrt(1e6 * 0.7));
    CHECK(std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta)) == doctest::Approx(e).epsilon(1e-12));
  }
}

TEST_CASE("tangential_force_never_exceeds_coulomb_limit") {
  Rng rng(7);
  ContactParams p;
  p.friction = 0.4;
  const LinearSpringDashpot law(p);
  int capped = 0, dashpot = 0;
  for (int trial = 0; trial < 100000; ++trial) {
    const double a = rng.uniform(0, 2 * std::numbers::pi);
    const Vec2 n{std::cos(a), std::sin(a)};
    const Vec2 u{rng.uniform(-3, 3), rng.uniform(-3, 3)};
    const double overlap = rng.uniform(0, 1e-3), m_e = rng.uniform(0.1, 1);
    const ContactForce f = law.evaluate(overlap, n, u, m_e);
    const double fn = norm(f.normal), ft = norm(f.tangential);
    REQUIRE(ft <= p.friction * fn * (1 + 1e-12));
    CHECK(std::fabs(dot(f.tangential, n)) <= 1e-12 * (ft + 1));  // tangential means tangential
    const Vec2 ut = u - dot(u, n) * n;
    CHECK(dot(f.tangential, ut) <= 0);  // it opposes sliding
    const double gamma_t = normal_damping(p.stiffness, m_e, p.restitution);
    if (gamma_t * norm(ut) < p.friction * fn) {
      ++dashpot;
      CHECK(ft == doctest::Approx(gamma_t * norm(ut)).epsilon(1e-12));
    } else {
      ++capped;
      CHECK(ft == doctest::Approx(p.friction * fn).epsilon(1e-12));
    }
  }
  CHECK(capped > 1000);  // both regimes were exercised
  CHECK(dashpot > 1000);
}

TEST_CASE("normal_force_is_spring_plus_dashpot_eq1") {
  ContactParams p;
  const LinearSpringDashpot law(p);
  const Vec2 n{0.6, 0.8};
  const Vec2 u{0.3, -0.2};
  const double overlap = 2e-4, m_e = 0.4;
  const ContactForce f = law.evaluate(overlap, n, u, m_e);
  const double gamma_n = normal_damping(p.stiffness, m_e, p.restitution);
  const double fn = -p.stiffness * overlap - gamma_n * dot(u, n);
  CHECK(f.normal.x == doctest::Approx(fn * n.x).epsilon(1e-14));
  CHECK(f.normal.y == doctest::Approx(fn * n.y).epsilon(1e-14));
}

TEST_SUITE_END();
