// The laws beyond the paper's against theory, on the engine (native backend), at the particle
// level of the DEM benchmarks of Chung & Ooi (Granular Matter 13, 643, 2011), in 2D with discs:
//  - test 1, the elastic normal impact (Hertz): duration, largest overlap and force;
//  - test 2, normal impacts with damping: with Tsuji's damping the restitution is the one asked
//    for at every impact speed, on a wall and between two grains;
//  - tests 6 and 7, oblique impacts: above the gross-sliding angle, the rebound follows the
//    Coulomb impulse (tangential speed and spin) for the spring as for the paper's dashpot; below
//    it, only the spring reverses the contact point's tangential velocity (tangential compliance).
// And statics: a grain on an incline below its friction angle stays put with the spring, and
// creeps with the paper's dashpot at the speed where the dashpot carries the weight's pull,
// m g sin(theta) / gamma_t; rolling resistance stops a rolling disc after 3 v0^2 / (4 mu_r g).
#include <cmath>
#include <numbers>

#include <doctest/doctest.h>

#include "box2d_backend/box2d_backend.h"
#include "contact/hertz.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;
using namespace silo::test;

namespace {

const std::vector<WallSegment> kFloor = {{{-100, 0}, {100, 0}}};

std::unique_ptr<NativeBackend> backend(const std::vector<Disc>& discs, const ContactParams& law, double g, double dt,
                                       const std::vector<WallSegment>& walls, bool rotation = true) {
  Effects e;
  e.rotation = rotation;
  return std::make_unique<NativeBackend>(grains(discs), BackendConfig{law, law, g, dt, e, {}}, walls, nullptr);
}

ContactParams hertz(double restitution, double friction = 0) {
  ContactParams p;
  p.normal = NormalModel::hertz;
  p.restitution = restitution;
  p.friction = friction;
  return p;
}

struct Impact {
  double duration = 0, max_overlap = 0, max_force = 0;
};

// A disc dropped onto the floor at speed v (or two discs at relative speed v), no gravity: the
// contact's record, step by step, until the grains part.
Impact impact(const ContactParams& law, double v, bool pair, double dt) {
  const double r = 0.5;
  std::vector<Disc> discs = pair ? std::vector<Disc>{{-r - 1e-4, 0, v / 2, 0, 0, r}, {r + 1e-4, 0, -v / 2, 0, 0, r}}
                                 : std::vector<Disc>{{0, r + 1e-4, 0, -v, 0, r}};
  auto b = backend(discs, law, 0, dt, pair ? std::vector<WallSegment>{} : kFloor, false);
  b->set_contact_recording(true);
  Impact out;
  bool touched = false;
  for (long step = 0; step < 10000000; ++step) {
    b->advance(1);
    const auto& c = b->recorded_contacts();
    if (c.empty()) {
      if (touched) break;
      continue;
    }
    touched = true;
    out.duration += dt;
    out.max_overlap = std::max(out.max_overlap, c[0].overlap);
    out.max_force = std::max(out.max_force, c[0].normal_force);
  }
  return out;
}

double rebound_speed(const ContactParams& law, double v, bool pair, double dt) {
  const double r = 0.5;
  std::vector<Disc> discs = pair ? std::vector<Disc>{{-r - 1e-4, 0, v / 2, 0, 0, r}, {r + 1e-4, 0, -v / 2, 0, 0, r}}
                                 : std::vector<Disc>{{0, r + 1e-4, 0, -v, 0, r}};
  auto b = backend(discs, law, 0, dt, pair ? std::vector<WallSegment>{} : kFloor, false);
  const double t = 3 * hertz_impact(law.stiffness, pair ? r / 2 : r, pair ? disc_mass(1, r) / 2 : disc_mass(1, r), v).duration + 4e-4 / v;
  b->advance(static_cast<long>(t / dt));
  const GrainState& s = b->state();
  return pair ? std::fabs(s.vx[index_of(s, 1)] - s.vx[index_of(s, 0)]) : s.vy[0];
}

}  // namespace

TEST_CASE("hertz_elastic_impact_lasts_and_presses_as_theory_says") {
  const ContactParams law = hertz(1.0);
  const double r = 0.5, m = disc_mass(1, r);
  for (const bool pair : {false, true}) {
    CAPTURE(pair);
    const double v = 0.5;
    const HertzImpact theory = hertz_impact(law.stiffness, pair ? r / 2 : r, pair ? m / 2 : m, v);
    const double dt = theory.duration / 400;
    const Impact got = impact(law, v, pair, dt);
    CHECK(got.duration == doctest::Approx(theory.duration).epsilon(2.0 / 400));
    CHECK(got.max_overlap == doctest::Approx(theory.max_overlap).epsilon(1e-4));
    CHECK(got.max_force == doctest::Approx(theory.max_force).epsilon(1e-4));
  }
}

TEST_CASE("hertz_with_tsuji_damping_rebounds_with_the_restitution_asked_for_at_every_speed") {
  for (const double e : {0.3, 0.7, 0.9}) {
    for (const bool pair : {false, true}) {
      for (const double v : {0.05, 0.5, 5.0}) {
        CAPTURE(e);
        CAPTURE(pair);
        CAPTURE(v);
        const double r = 0.5, m = disc_mass(1, r);
        const double tc = hertz_impact(1e6, pair ? r / 2 : r, pair ? m / 2 : m, v).duration;
        CHECK(rebound_speed(hertz(e), v, pair, tc / 1000) / v == doctest::Approx(e).epsilon(2e-3));
      }
    }
  }
}

namespace {

struct Rebound {
  double vt, spin_r, contact_vt;  // the centre's tangential speed, R w, the contact point's tangential speed
};

// A disc hitting the floor at speed 1 with the tangential share `tangent` of its speed.
Rebound oblique(const ContactParams& law, double vt0, double vn0) {
  const double r = 0.5, dt = 2e-5;
  auto b = backend({{0, r + 1e-4, vt0, -vn0, 0, r}}, law, 0, dt, kFloor);
  b->advance(static_cast<long>(0.02 / dt));
  const GrainState& s = b->state();
  return {s.vx[0], s.omega[0] * r, s.vx[0] + s.omega[0] * r};  // the contact point is below: v + w z x (-R y) = v + w R x
}

ContactParams spring_law() {
  ContactParams p;
  p.tangential = TangentialModel::spring;
  p.tangential_stiffness = 2.0 / 7.0 * p.stiffness;
  return p;
}

}  // namespace

TEST_CASE("oblique_impacts_follow_coulomb_above_the_sliding_angle_and_only_the_spring_reverses_below") {
  const ContactParams dashpot;  // the paper's law
  const ContactParams spring = spring_law();
  const double mu = dashpot.friction, e = dashpot.restitution, vn = 1;
  // Gross sliding all through the contact: v_t / v_n > (1 + kappa) mu (1 + e), kappa = m R^2 / I = 2;
  // and for the dashpot, gamma_t u_t above mu F_n at the peak force too (u_t > 6 here).
  const double sliding_ratio = 3 * mu * (1 + e);
  for (const ContactParams& law : {dashpot, spring}) {
    const Rebound r = oblique(law, 5 * sliding_ratio * vn, vn);
    // Coulomb's impulse mu (1 + e) m v_n on the centre, and twice it on R w (I = m R^2 / 2).
    CHECK(r.vt == doctest::Approx(5 * sliding_ratio * vn - mu * (1 + e) * vn).epsilon(2e-3));
    CHECK(r.spin_r == doctest::Approx(-2 * mu * (1 + e) * vn).epsilon(2e-3));
  }
  // Below it: the dashpot brings the contact point to rest and no further; the spring, stretched
  // while the contact sticks, throws it back the other way.
  const double small = 0.2 * sliding_ratio * vn;
  const Rebound d = oblique(dashpot, small, vn), s = oblique(spring, small, vn);
  MESSAGE("contact point's tangential speed after / before: dashpot ", d.contact_vt / small, ", spring ", s.contact_vt / small);
  CHECK(d.contact_vt >= -1e-3 * small);
  CHECK(s.contact_vt < -0.3 * small);
}

namespace {

// A disc resting on an incline of angle theta (no spin: a disc would roll), the weight's pull
// below Coulomb's limit. Returns how far it moved along the incline in `time`, after `settle`.
double incline_travel(const ContactParams& law, double theta, double settle, double time, double* speed = nullptr) {
  const double r = 0.5, m = disc_mass(1, r), g = 1, dt = 1e-4;
  const Vec2 t{std::cos(theta), std::sin(theta)}, n{-std::sin(theta), std::cos(theta)};
  const std::vector<WallSegment> incline = {{-100.0 * t, 100.0 * t}};
  const double rest = r - m * g * std::cos(theta) / law.stiffness;  // at the static overlap
  auto b = backend({{rest * n.x, rest * n.y, 0, 0, 0, r}}, law, g, dt, incline, false);
  b->advance(static_cast<long>(settle / dt));
  const double start = dot(Vec2{b->state().x[0], b->state().y[0]}, t);
  b->advance(static_cast<long>(time / dt));
  const GrainState& s = b->state();
  if (speed) *speed = dot(Vec2{s.vx[0], s.vy[0]}, t);
  return dot(Vec2{s.x[0], s.y[0]}, t) - start;
}

}  // namespace

TEST_CASE("on_an_incline_below_the_friction_angle_the_spring_holds_and_the_dashpot_creeps") {
  const double theta = 10 * std::numbers::pi / 180;  // tan 10 deg = 0.18 < mu = 0.4
  const ContactParams dashpot;
  double speed = 0;
  const double creep = incline_travel(dashpot, theta, 1, 4, &speed);
  // The dashpot carries the pull only while sliding: gamma_t u = m g sin(theta), gamma_t = gamma_n (m_e = m).
  const double r = 0.5, m = disc_mass(1, r);
  const double predicted = m * std::sin(theta) / normal_damping(dashpot.stiffness, m, dashpot.restitution);
  MESSAGE("dashpot creep ", creep / 4, " d per unit time, predicted ", -predicted);
  CHECK(creep / 4 == doctest::Approx(-predicted).epsilon(1e-3));
  CHECK(speed == doctest::Approx(-predicted).epsilon(1e-3));
  // The spring: after the first settling it does not move (the spring's stretch m g sin / k_t).
  const double held = incline_travel(spring_law(), theta, 1, 4);
  MESSAGE("spring travel in 4 time units ", held);
  CHECK(std::fabs(held) < 1e-9);
}

TEST_CASE("rolling_resistance_stops_a_rolling_disc_where_theory_says") {
  ContactParams p = spring_law();
  p.rolling = RollingModel::sds;
  p.rolling_stiffness = 1e4;
  p.rolling_friction = 0.05;
  const double r = 0.5, m = disc_mass(1, r), g = 1, v0 = 0.5, dt = 1e-4;
  auto b = backend({{0, r - m * g / p.stiffness, v0, 0, -v0 / r, r}}, p, g, dt, kFloor);  // rolling without slip
  // The slider's torque mu_r m g R against the spin: (3/2) m v dv/dt = -mu_r m g v.
  const double stop_time = v0 / (2.0 / 3.0 * p.rolling_friction * g);
  const double distance = 3 * v0 * v0 / (4 * p.rolling_friction * g);
  b->advance(static_cast<long>(0.5 * stop_time / dt));
  CHECK(b->state().vx[0] == doctest::Approx(v0 / 2).epsilon(2e-3));
  b->advance(static_cast<long>(1.0 * stop_time / dt));
  const GrainState& s = b->state();
  MESSAGE("stopped after ", s.x[0], " (theory ", distance, "), speed ", s.vx[0]);
  CHECK(s.x[0] == doctest::Approx(distance).epsilon(2e-3));
  CHECK(std::fabs(s.vx[0]) < 1e-3);
}

TEST_SUITE_END();
