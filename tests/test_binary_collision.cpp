// Binary collisions through the native backend at the paper's time step: the restitution
// coefficient that comes out is the one that went in (Eq. 4), for equal and unequal masses and
// against a wall, and the contact lasts the damped half period.
#include <cmath>

#include <doctest/doctest.h>

#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;
using namespace silo::test;

namespace {

struct Outcome {
  double restitution;
  double contact_time;
};

// Two discs approach head-on along x; returns -(relative normal velocity after)/(before).
Outcome head_on(double r1, double r2, double e, double dt) {
  ContactParams p;
  p.restitution = e;
  const double v = 0.5;
  auto b = native({{-r1 - 0.01, 0, v, 0, 0, r1}, {r2 + 0.01, 0, -v, 0, 0, r2}}, p, 0, dt);
  long in_contact = 0;
  for (long step = 0; step < 5000000; ++step) {
    b->advance(1);
    const GrainState& s = b->state();
    const std::size_t i = index_of(s, 0), j = index_of(s, 1);
    const double gap = s.x[j] - s.x[i] - r1 - r2;
    if (gap < 0) ++in_contact;
    if (in_contact > 0 && gap > 0.005) {
      return {-(s.vx[j] - s.vx[i]) / (-2 * v), static_cast<double>(in_contact) * dt};
    }
  }
  return {NAN, NAN};
}

Outcome disc_on_wall(double r, double e, double dt) {
  ContactParams p;
  p.restitution = e;
  const double v = 0.5;
  auto b = native({{0, r + 0.01, 0, -v, 0, r}}, p, 0, dt, {{{-5, 0}, {5, 0}}});
  long in_contact = 0;
  for (long step = 0; step < 5000000; ++step) {
    b->advance(1);
    const GrainState& s = b->state();
    if (s.y[0] < r) ++in_contact;
    if (in_contact > 0 && s.y[0] > r + 0.005) return {s.vy[0] / v, static_cast<double>(in_contact) * dt};
  }
  return {NAN, NAN};
}

}  // namespace

// With the contact resolved in time (2000 steps per contact) the law returns its input.
TEST_CASE("restitution_matches_input_equal_and_unequal_masses") {
  for (double e : {0.5, 0.9, 1.0}) {
    for (double r2 : {0.5, 0.3}) {
      CAPTURE(e);
      CAPTURE(r2);
      ContactParams p;
      p.restitution = e;
      const double m1 = disc_mass(1, 0.5), m2 = disc_mass(1, r2);
      const double t_c = contact_duration(p, m1 * m2 / (m1 + m2));
      const double dt = t_c / 2000;
      const Outcome o = head_on(0.5, r2, e, dt);
      CHECK(o.restitution == doctest::Approx(e).epsilon(1e-3));
      CHECK(o.contact_time == doctest::Approx(t_c).epsilon(1e-3));  // the damped half period
    }
  }
}

TEST_CASE("restitution_matches_input_disc_wall") {
  for (double e : {0.5, 0.9, 1.0}) {
    CAPTURE(e);
    ContactParams p;
    p.restitution = e;
    const double t_c = contact_duration(p, disc_mass(1, 0.5));  // a wall: m_e = m
    const Outcome o = disc_on_wall(0.5, e, t_c / 2000);
    CHECK(o.restitution == doctest::Approx(e).epsilon(1e-3));
    CHECK(o.contact_time == doctest::Approx(t_c).epsilon(1e-3));
  }
}

// At the paper's dt = 1e-4 a contact of two unit discs lasts ~18 steps. The outcome then depends
// on where in a step the contact begins (the force switches on between steps): measured over
// 20 phases, e = 0.9 comes out within 1% in the worst case and within 1e-3 on average.
TEST_CASE("restitution_at_the_papers_time_step_is_within_one_percent") {
  const double e = 0.9, dt = 1e-4, v = 0.5;
  double worst = 0, mean = 0;
  const int phases = 20;
  for (int k = 0; k < phases; ++k) {
    ContactParams p;
    p.restitution = e;
    const double gap = 0.01 + 2 * v * dt * k / phases;  // shifts the onset through one step
    auto b = native({{-0.5 - gap / 2, 0, v, 0, 0, 0.5}, {0.5 + gap / 2, 0, -v, 0, 0, 0.5}}, p, 0, dt);
    b->advance(static_cast<long>(0.05 / dt));
    const GrainState& s = b->state();
    const double out = (s.vx[index_of(s, 1)] - s.vx[index_of(s, 0)]) / (2 * v);
    worst = std::max(worst, std::fabs(out - e));
    mean += (out - e) / phases;
  }
  MESSAGE("e = 0.9 at dt = 1e-4: worst error " << worst << ", mean error " << mean);
  CHECK(worst < 1e-2);
  CHECK(std::fabs(mean) < 1e-3);
}

TEST_CASE("restitution_error_shrinks_with_the_time_step") {
  // Without damping the scheme is second order: 4x smaller dt, ~16x smaller error.
  const double e = 1.0;
  const double err_coarse = std::fabs(head_on(0.5, 0.5, e, 1e-4).restitution - e);
  const double err_fine = std::fabs(head_on(0.5, 0.5, e, 2.5e-5).restitution - e);
  CHECK(err_fine < err_coarse / 4);
}

TEST_SUITE_END();
