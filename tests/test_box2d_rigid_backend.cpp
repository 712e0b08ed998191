// Box2D's own rigid-body solver as a backend: where rigid-body theory has an answer (free fall
// under symplectic Euler, restitution as a velocity ratio, Coulomb sliding into rolling at 2/3 of
// the initial speed), Box2D gives it; the scenario's grain-grain and grain-wall values reach the
// contacts unmixed; the silo scene (reinsertion, removal, recorded forces) runs on it; and the
// scenario loader checks a rigid time step by its own rule.
#include <cmath>

#include <box2d/box2d.h>
#include <doctest/doctest.h>

#include "box2d_backend/box2d_rigid_backend.h"
#include "src/sim/member_run.h"
#include "src/sim/scenario.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

BackendConfig rigid_config(double restitution, double friction, double gravity, double dt, double threshold = 0.01) {
  ContactParams p;
  p.restitution = restitution, p.friction = friction;
  BackendConfig c{p, p, gravity, dt, Effects{}, {}};
  c.rigid.restitution_threshold = threshold;
  c.effects.normal_damping = restitution < 1, c.effects.friction = friction > 0;
  return c;
}

const std::vector<WallSegment> kFloor = {{{-50, 0}, {50, 0}}};

}  // namespace

TEST_CASE("rigid_free_fall_follows_symplectic_euler_in_float") {
  const double dt = 1.0 / 600, g = 1;
  Box2DRigidBackend b(test::grains({{0, 100, 0.5, 0, 0, 0.5}}), rigid_config(0.9, 0.4, g, dt), {}, nullptr);
  const long n = 600;
  b.advance(n);
  // v_k = -g k dt, y_n = y_0 - g dt^2 n (n + 1) / 2: the continuum answer plus g t dt / 2.
  const double t = static_cast<double>(n) * dt;
  CHECK(b.state().vy[0] == doctest::Approx(-g * t).epsilon(1e-6));
  CHECK(std::fabs(b.state().y[0] - (100 - g * dt * dt * n * (n + 1) / 2)) < 1e-4);  // float positions near y = 100
  CHECK(std::fabs(b.state().x[0] - (0.5 * t)) < 1e-5);
  CHECK(b.name() == "box2d_rigid");
}

TEST_CASE("rigid_restitution_is_the_ratio_of_rebound_to_impact_speed_above_the_threshold") {
  for (double e : {0.3, 0.9}) {
    // Head on into the floor at speed 2, no gravity: the rebound speed is e times the impact speed.
    Box2DRigidBackend b(test::grains({{0, 0.6, 0, -2, 0, 0.5}}), rigid_config(e, 0.4, 0, 1e-3), kFloor, nullptr);
    b.advance(200);
    CHECK(b.state().vy[0] == doctest::Approx(2 * e).epsilon(1e-5));
    CHECK(b.state().vx[0] == 0);
  }
  // Below rigid.restitution_threshold the impact is perfectly inelastic (Box2D's rule).
  Box2DRigidBackend slow(test::grains({{0, 0.51, 0, -0.005, 0, 0.5}}), rigid_config(0.9, 0.4, 0, 1e-3), kFloor, nullptr);
  slow.advance(100);
  CHECK(std::fabs(slow.state().vy[0]) < 1e-6);
}

TEST_CASE("rigid_contacts_take_the_grain_pair_and_wall_values_unmixed") {
  // Box2D would mix e as max(e_grain, e_wall) = 0.9 everywhere; the scenario says 0.3 between grains.
  BackendConfig c = rigid_config(0.3, 0.4, 0, 1e-3);
  c.walls.restitution = 0.9;
  Box2DRigidBackend b(test::grains({{-1, 5, 1, 0, 0, 0.5}, {1, 5, -1, 0, 0, 0.5}, {0, 0.6, 0, -2, 0, 0.5}}), c, kFloor, nullptr);
  b.advance(800);
  const GrainState& s = b.state();
  CHECK(s.vx[1] - s.vx[0] == doctest::Approx(0.3 * 2).epsilon(1e-5));  // grain-grain: 0.3
  CHECK(s.vy[2] == doctest::Approx(0.9 * 2).epsilon(1e-5));            // grain-wall: 0.9
}

TEST_CASE("rigid_sliding_disc_decelerates_at_mu_g_then_rolls_with_box2d_contact_geometry") {
  const double mu = 0.4, g = 1, v0 = 3, dt = 1.0 / 600, r = 0.5;
  Box2DRigidBackend b(test::grains({{0, r, v0, 0, 0, r}}), rigid_config(0.5, mu, g, dt), kFloor, nullptr);
  b.advance(60);  // 0.1 time units: still sliding
  CHECK(b.state().vx[0] == doctest::Approx(v0 - mu * g * 60 * dt).epsilon(2e-3));
  b.advance(3000);  // sliding ends near t = v0 / (3 mu g) = 2.5
  // Box2D's walls carry a skin (b2_polygonRadius) and its position solver leaves b2_linearSlop of
  // overlap: the disc rests at r + skin - slop, and the contact point, midway between the two
  // surfaces, is a = r - slop / 2 from the centre. Rolling is v = -omega a, reached at
  // v = v0 (2 a^2 / r^2) / (1 + 2 a^2 / r^2) (2/3 v0 for a = r).
  const double a = r - b2_linearSlop / 2, k = 2 * a * a / (r * r);
  CHECK(b.state().y[0] == doctest::Approx(r + b2_polygonRadius - b2_linearSlop).epsilon(1e-6));
  CHECK(b.state().vx[0] == doctest::Approx(v0 * k / (1 + k)).epsilon(1e-4));  // measured 2e-5 (float32 solver)
  CHECK(b.state().omega[0] * a == doctest::Approx(-b.state().vx[0]).epsilon(1e-5));
  CHECK(std::fabs(b.state().vx[0] - 2 * v0 / 3) < 0.01);  // within 0.5% of the point-contact answer
}

TEST_CASE("rigid_recorded_contact_force_of_a_resting_disc_is_its_weight") {
  Box2DRigidBackend b(test::grains({{0, 0.5, 0, 0, 0, 0.5}}), rigid_config(0.5, 0.4, 1, 1.0 / 600), kFloor, nullptr);
  b.advance(600);
  b.set_contact_recording(true);
  b.advance(1);
  REQUIRE(b.recorded_contacts().size() == 1);
  const ContactRecord& c = b.recorded_contacts()[0];
  CHECK(c.wall == 0);
  CHECK(c.normal_force == doctest::Approx(b.state().mass[0]).epsilon(1e-4));  // m g, g = 1
  CHECK(c.ny == doctest::Approx(-1));                                         // towards the wall
  CHECK(c.overlap <= 2 * b.resting_overlap());
}

TEST_CASE("float32_positions_freeze_slow_grains_far_from_box2ds_origin_and_a_shifted_origin_frees_them") {
  // Box2D's positions are float32: at 300 d above its origin a position moves in steps of
  // 2^-23 x 256 = 3.05e-5 d, so a grain slower than half a step per dt does not move at all.
  // At the top of the paper's fill (y ~ 305), with dt = 1/600, that is 0.0092 d per time unit.
  const double dt = 1.0 / 600, y = 300.25, ulp = std::ldexp(1.0, -23 + 8);
  CHECK(static_cast<double>(std::nextafter(static_cast<float>(y), 1e9f)) - static_cast<float>(y) == doctest::Approx(ulp));
  const double slow = 0.25 * ulp / dt;  // a quarter of a step per dt: 0.0046 d per time unit
  auto travelled = [&](double origin_y) {
    BackendConfig c = rigid_config(0.5, 0.4, 0, dt);
    c.rigid.origin_y = origin_y;
    Box2DRigidBackend b(test::grains({{0, y, 0, -slow, 0, 0.5}}), c, {}, nullptr);
    const double y0 = b.state().y[0];
    b.advance(600);
    return y0 - b.state().y[0];
  };
  const double at_base = travelled(0), at_grain = travelled(300);
  MESSAGE("a grain at y = " << y << " moving down at " << slow << " for 1 time unit: origin at the base " << at_base
                            << " d, origin at 300: " << at_grain << " d (exact " << slow << ")");
  CHECK(at_base == 0);                                     // frozen: every step rounds back
  CHECK(at_grain == doctest::Approx(slow).epsilon(1e-3));  // near its origin it moves as it should
  // Otherwise the shift is a translation: a grain dropped on the floor bounces the same way,
  // within the float32 step at its distance from each origin.
  auto bounce = [&](double origin_y) {
    BackendConfig c = rigid_config(0.5, 0.4, 1, dt);
    c.rigid.origin_y = origin_y;
    Box2DRigidBackend b(test::grains({{0, 0.6, 0, 0, 0, 0.5}}), c, kFloor, nullptr);
    std::vector<double> ys;
    for (int k = 0; k < 60; ++k) b.advance(10), ys.push_back(b.state().y[0]);
    return ys;
  };
  const auto near = bounce(0), far = bounce(300);
  double worst = 0;
  for (std::size_t k = 0; k < near.size(); ++k) worst = std::max(worst, std::fabs(near[k] - far[k]));
  MESSAGE("the bounce with the origin at the floor and 300 d away differs by at most " << worst << " d");
  CHECK(worst > 0);             // the far origin rounds to its coarser step
  CHECK(worst < 100 * ulp);     // and nothing else changes
}

TEST_CASE("a_small_silo_drains_on_box2d_rigid_with_reinsertion_and_without") {
  const std::vector<std::string> small = {"silo.width=12", "silo.outlet.width=5", "grains.count=200", "ensemble.members=1",
                                          "filling.max_settle_time=5", "time.transient=2", "time.duration=5", "time.dt=0.005",
                                          "time.sample_every=4"};
  const Scenario s = parse_scenario("{}", "small.json", small, Solver::Rigid);
  MemberRun run(s, "box2d_rigid", 0);
  REQUIRE(run.run(RunControl{}));
  CHECK(run.result().lost == 0);
  CHECK(run.result().total().discharged > 20);
  CHECK(run.result().reinserted > 20);
  CHECK(run.backend().state().size() == 200);

  std::vector<std::string> draining = small;
  draining.push_back("effects.reinsertion=false");
  MemberRun drain(parse_scenario("{}", "small.json", draining, Solver::Rigid), "box2d_rigid", 0);
  REQUIRE(drain.run(RunControl{}));
  CHECK(drain.result().removed > 20);
  CHECK(drain.backend().state().size() == 200 - static_cast<std::size_t>(drain.result().removed));
}

TEST_CASE("a_rigid_time_step_is_checked_by_its_own_rule") {
  // dt = 0.005 is far above the soft-contact stability bound but fine for a rigid solver...
  CHECK_THROWS_WITH_AS(parse_scenario("{}", "s.json", {"time.dt=0.005", "grains.count=200"}),
                       doctest::Contains("stability bound"), ScenarioError);
  CHECK_NOTHROW(parse_scenario("{}", "s.json", {"time.dt=0.005", "grains.count=200"}, Solver::Rigid));
  // ... while a step that moves the fastest grain by more than its radius is refused for both.
  CHECK_THROWS_WITH_AS(parse_scenario("{}", "s.json", {"time.dt=0.2", "grains.count=200"}, Solver::Rigid),
                       doctest::Contains("box2d_rigid allows less than"), ScenarioError);
  CHECK_THROWS_WITH_AS(parse_scenario("{}", "s.json", {"rigid.velocity_iterations=0"}, Solver::Rigid),
                       doctest::Contains("rigid.velocity_iterations"), ScenarioError);
}

TEST_SUITE_END();
