// Each contact sub-model of contact/ alone, as a pure function of the pair state, against its
// theory: Hertz's force is the derivative of its energy; the Tsuji damping factor gives the
// restitution it was found for, and the linear one is Eq. (4); the tangential spring holds with
// F = -k_t xi below Coulomb, slides at mu F_n above it with the spring reset to that force, and
// keeps its stretch in the tangent plane at its length; the rolling slider opposes the relative
// spin; the composed law with the paper's sub-models gives the paper's forces.
#include <cmath>
#include <numbers>

#include <doctest/doctest.h>

#include "contact/hertz.h"
#include "contact/linear_spring_dashpot.h"
#include "contact/material_law.h"
#include "contact/restitution_damping.h"
#include "contact/rolling_resistance.h"
#include "contact/tangential_spring.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;

TEST_CASE("hertz_force_is_the_derivative_of_its_energy") {
  const double k = 2e5, r_e = 0.25;
  for (double delta : {1e-5, 1e-3, 2e-2}) {
    const double h = delta * 1e-6;
    const double slope = (hertz_energy(k, r_e, delta + h) - hertz_energy(k, r_e, delta - h)) / (2 * h);
    CHECK(hertz_force(k, r_e, delta).elastic == doctest::Approx(slope).epsilon(1e-7));
    CHECK(hertz_force(k, r_e, delta).radius == doctest::Approx(std::sqrt(r_e * delta)));
  }
}

TEST_CASE("dmt_pulls_with_four_pi_w_r_while_touching") {
  CHECK(dmt_pull_off(0.5, 0.25) == doctest::Approx(4 * std::numbers::pi * 0.5 * 0.25));
}

TEST_CASE("the_linear_damping_factor_is_the_papers_eq_4") {
  for (double e : {0.05, 0.5, 0.9, 0.999}) CHECK(linear_damping_factor(e) * std::sqrt(3.0 * 0.7) == doctest::Approx(normal_damping(3.0, 0.7, e)).epsilon(1e-14));
  CHECK(linear_damping_factor(1.0) == 0.0);
}

TEST_CASE("the_hertz_damping_factor_gives_the_restitution_it_was_found_for") {
  double last = 0;
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    const double alpha = hertz_damping_factor(e);
    CHECK(hertz_restitution(alpha) == doctest::Approx(e).epsilon(1e-9));
    if (last > 0) CHECK(alpha < last);  // less damping, more rebound
    last = alpha;
  }
  CHECK(hertz_restitution(0) == doctest::Approx(1).epsilon(1e-6));  // the scaled ODE is integrated to 1e-6
  CHECK(hertz_damping_factor(1.0) == 0.0);
}

TEST_CASE("tangential_spring_holds_below_coulomb_and_slides_at_it") {
  const Vec2 n{0, -1};  // i above j
  const double kt = 1e4, gamma = 2, dt = 1e-4;
  SUBCASE("stick: F = -k_t xi - gamma u_t") {
    const auto s = tangential_spring(Vec2{1e-5, 0}, n, Vec2{0.01, 0}, kt, gamma, 10.0, dt, true);
    CHECK(s.displacement.x == doctest::Approx(1e-5 + 0.01 * dt));
    CHECK(s.force.x == doctest::Approx(-kt * s.displacement.x - gamma * 0.01));
    CHECK(s.force.y == 0.0);
  }
  SUBCASE("slide: |F| = mu F_n, and the spring is what that force requires") {
    const double cap = 0.05;
    const auto s = tangential_spring(Vec2{1e-3, 0}, n, Vec2{0.01, 0}, kt, gamma, cap, dt, true);
    CHECK(norm(s.force) == doctest::Approx(cap));
    CHECK(s.force.x < 0);  // against the stretch
    const Vec2 back = -kt * s.displacement - gamma * Vec2{0.01, 0};
    CHECK(back.x == doctest::Approx(s.force.x).epsilon(1e-12));
  }
  SUBCASE("not advanced: the stretch is read, not moved") {
    const auto s = tangential_spring(Vec2{1e-5, 0}, n, Vec2{0.01, 0}, kt, gamma, 10.0, dt, false);
    CHECK(s.displacement.x == 1e-5);
  }
  SUBCASE("no stretch and no slip speed: no force") {
    const auto s = tangential_spring(Vec2{0, 0}, n, Vec2{0, 0}, kt, gamma, 0.0, dt, true);
    CHECK(s.force.x == 0.0);
    CHECK(s.force.y == 0.0);
  }
}

TEST_CASE("the_stretch_turns_into_the_tangent_plane_at_its_length") {
  const double angle = 0.3;
  const Vec2 n{std::sin(angle), -std::cos(angle)};  // the contact turned by 0.3 rad from (0, -1)
  const Vec2 xi{2e-4, 0};                            // stored in the old tangent plane
  const Vec2 turned = turn_into_tangent_plane(xi, n, 1e4, 1.0);
  CHECK(std::fabs(dot(turned, n)) < 1e-18);
  CHECK(norm(turned) == doctest::Approx(norm(xi)).epsilon(1e-14));
  CHECK(dot(turned, xi) > 0);
}

TEST_CASE("rolling_resistance_opposes_the_relative_spin") {
  const Vec2 n{0, -1};  // the floor (j) below i
  for (double spin : {-2.0, 3.0}) {
    // The slider: a torque of mu_r F_n R_e against w_i - w_j once the spring has stretched.
    Vec2 psi{0, 0};
    RollingResult r{};
    for (int k = 0; k < 2000; ++k) r = rolling_resistance(psi, n, spin, 0.5, 1e3, 0, 0.01, 1e-4, true), psi = r.displacement;
    CHECK(r.torque * spin < 0);
    CHECK(std::fabs(r.torque) == doctest::Approx(0.5 * 0.01).epsilon(1e-12));
  }
}

TEST_CASE("the_composed_law_with_the_papers_sub_models_gives_the_papers_forces") {
  ContactParams p;  // linear, dashpot, no rolling: the paper's law
  const MaterialLaw law(p, 1e-4);
  const LinearSpringDashpot paper(p);
  ContactMemory memory;
  for (const Vec2 u : {Vec2{0.3, -0.2}, Vec2{1e-4, 2.0}, Vec2{-3, 0.01}}) {
    const Vec2 n{0.6, 0.8};
    const double m_e = 0.3, delta = 2e-4;
    const MaterialForce f = law.evaluate({delta, n, u, 0, m_e, 0.25}, memory, true);
    const ContactForce g = paper.evaluate(delta, n, u, m_e);
    CHECK(f.force.x == doctest::Approx(g.normal.x + g.tangential.x).epsilon(1e-12));
    CHECK(f.force.y == doctest::Approx(g.normal.y + g.tangential.y).epsilon(1e-12));
    CHECK(f.tangential.x == doctest::Approx(g.tangential.x).epsilon(1e-12));
    CHECK(f.rolling_torque == 0.0);
  }
}

TEST_SUITE_END();
