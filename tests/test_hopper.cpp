// Hoppers (silo.hopper.angle): walls inclined from the vertical, from the outlet's corners to the
// side walls. Their walls meet the corners for any outlet; a grain on one feels the statics of an
// incline (frictionless, it slides at g cos(theta) on the normal force m g sin(theta); with the
// tangential spring, it stays); the filling keeps inside them; a hopper silo flows, is sampled at
// y = 0 and loses nothing; 90 degrees is the flat silo, bit for bit.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <doctest/doctest.h>

#include "src/sim/filling.h"
#include "src/sim/member_run.h"
#include "src/sim/scenario.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;
using namespace silo::test;

namespace {

const char* kHopper = R"({"silo": {"width": 20, "outlet": {"width": 6}, "hopper": {"angle": 30}},
  "grains": {"count": 600}, "filling": {"max_settle_time": 4}, "time": {"transient": 2, "duration": 3},
  "ensemble": {"members": 1}})";

Scenario hopper(const std::vector<std::string>& sets = {}) { return parse_scenario(kHopper, "hopper.json", sets); }

std::string refused(const std::string& set) {
  try {
    hopper({set});
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

double angle_from_vertical(const WallSegment& w) { return std::atan2(std::fabs(w.b.x - w.a.x), std::fabs(w.b.y - w.a.y)); }

}  // namespace

TEST_CASE("hopper_walls_meet_the_outlet_corners_and_the_side_walls") {
  const double theta = 30 * std::numbers::pi / 180;
  const SiloGeometry g = silo_geometry(hopper());
  const std::vector<WallSegment> w = g.walls(false);
  REQUIRE(w.size() == 4);
  const double top = 7 / std::tan(theta);  // (W - D)/2 across at 30 degrees
  CHECK(w[0].a.x == -10); CHECK(w[0].a.y == doctest::Approx(top));  // side walls from the hopper's top
  CHECK(w[1].a.x == 10); CHECK(w[1].a.y == doctest::Approx(top));
  CHECK(w[2].a.x == -10); CHECK(w[2].b.x == -3); CHECK(w[2].b.y == 0);  // down to the outlet's corners
  CHECK(w[3].a.x == 3); CHECK(w[3].a.y == 0); CHECK(w[3].b.x == 10);
  CHECK(angle_from_vertical(w[2]) == doctest::Approx(theta));
  CHECK(angle_from_vertical(w[3]) == doctest::Approx(theta));
  // Closed: a lid over the outlet alone.
  const std::vector<WallSegment> closed = g.walls(true);
  REQUIRE(closed.size() == 5);
  CHECK(closed[4].a.x == -3); CHECK(closed[4].b.x == 3);
  // Eccentric, flush with the right wall (s = 0): no right hopper wall, the right wall from y = 0.
  const SiloGeometry e = silo_geometry(hopper({"silo.outlet.gap_to_right_wall=0"}));
  const std::vector<WallSegment> we = e.walls(false);
  REQUIRE(we.size() == 3);
  CHECK(we[1].a.y == 0);
  CHECK(we[2].b.x == 4); CHECK(we[2].a.y == doctest::Approx(14 / std::tan(theta)));
  // The settled fill height counts the hopper's missing corners.
  const Scenario s = hopper();
  CHECK(s.silo.fill_height * 20 == doctest::Approx(600 * s.mean_disc_area() / kSettledSolidFraction + 7 * top));
}

TEST_CASE("a_hopper_is_refused_where_it_cannot_hold_its_grains_naming_the_key") {
  CHECK(refused("silo.hopper.angle=0").find("'silo.hopper.angle' must be in (0, 90]") != std::string::npos);
  CHECK(refused("silo.hopper.angle=95").find("'silo.hopper.angle' must be in (0, 90]") != std::string::npos);
  CHECK(refused("silo.hopper.angle=5").find("raises the hopper walls to y = 80") != std::string::npos);
  CHECK(refused("silo.base.grain_diameter=1").find("'silo.base.grain_diameter' must be 0 with a hopper") != std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"x": 4, "y": 2, "diameter": 1}])").find("'silo.obstacles[0]' reaches a hopper wall") !=
        std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"x": 0, "y": 5, "diameter": 2}])").empty());
}

namespace {

// A disc resting on the left hopper wall, half way up, at the overlap that carries the weight's
// normal part: how far it travels down the wall in `time`, and its final distance from the wall.
struct Travel {
  double along = 0, gap = 0;
};
Travel on_the_hopper_wall(const ContactParams& law, double time, double settle = 0) {
  const SiloGeometry g = silo_geometry(hopper());
  const WallSegment wall = g.walls(false)[2];  // from the left wall's foot down to the outlet corner
  const Vec2 down = (1 / std::hypot(wall.b.x - wall.a.x, wall.b.y - wall.a.y)) * (wall.b - wall.a);
  const Vec2 n{-down.y, down.x};  // into the hopper
  const double theta = g.hopper_angle, r = 0.5, m = disc_mass(1, r), gravity = 1, dt = 1e-4;
  const double rest = r - m * gravity * std::sin(theta) / law.stiffness;
  const Vec2 c = 0.5 * (wall.a + wall.b) + rest * n;
  Effects e;
  e.rotation = false;  // a disc would roll
  NativeBackend b(grains({{c.x, c.y, 0, 0, 0, r}}), BackendConfig{law, law, gravity, dt, e, {}}, {wall}, nullptr);
  b.advance(static_cast<long>(settle / dt));
  const Vec2 start{b.state().x[0], b.state().y[0]};
  b.advance(static_cast<long>(time / dt));
  const Vec2 p{b.state().x[0], b.state().y[0]};
  return {dot(p - start, down), dot(p - wall.a, n)};
}

}  // namespace

TEST_CASE("a_grain_on_a_hopper_wall_feels_the_statics_of_an_incline") {
  const double theta = 30 * std::numbers::pi / 180, r = 0.5, m = disc_mass(1, r), time = 2;
  ContactParams frictionless;
  frictionless.friction = 0;
  const Travel slide = on_the_hopper_wall(frictionless, time);
  MESSAGE("frictionless: ", slide.along, " down the wall in ", time, ", theory ", 0.5 * std::cos(theta) * time * time);
  CHECK(slide.along == doctest::Approx(0.5 * std::cos(theta) * time * time).epsilon(1e-4));
  // The normal force m g sin(theta) at the overlap it asks of k_n.
  CHECK(r - slide.gap == doctest::Approx(m * std::sin(theta) / frictionless.stiffness).epsilon(1e-3));
  // tan(60 deg) from the horizontal is 1.7 > mu: with friction 0.4 and the spring it slides
  // after all; at mu = 2 it holds.
  ContactParams spring;
  spring.tangential = TangentialModel::spring;
  spring.tangential_stiffness = 2.0 / 7.0 * spring.stiffness;
  spring.friction = 2;
  // Once the spring has taken up the weight's pull (its stretch m g cos(theta) / k_t), it holds.
  const Travel held = on_the_hopper_wall(spring, time, 1);
  MESSAGE("spring, mu 2: ", held.along, " down the wall after settling");
  CHECK(std::fabs(held.along) < 1e-9);
  spring.friction = 0.4;
  CHECK(on_the_hopper_wall(spring, time).along > 0.1);
}

TEST_CASE("the_filling_keeps_inside_the_hopper_and_keeps_the_count") {
  for (const bool poured : {false, true}) {
    CAPTURE(poured);
    Scenario s = hopper({"silo.outlet.center=2"});
    s.filling.poured = poured;
    const SiloGeometry g = silo_geometry(s);
    Rng rng(4);
    const GrainState st = fill_silo(s, g, rng);
    REQUIRE(st.size() == 600);
    double top = 0;
    for (std::size_t i = 0; i < st.size(); ++i) {
      CHECK_FALSE(g.outside_hopper(st.x[i], st.y[i], st.radius[i]));
      top = std::max(top, st.y[i] + st.radius[i]);
    }
    CHECK(top <= initial_fill_top(s) + 1e-9);
    CHECK(top > std::max(g.hopper_top_left(), g.hopper_top_right()));
  }
}

TEST_CASE("a_hopper_silo_flows_is_sampled_at_the_outlet_and_loses_nothing") {
  const Scenario s = hopper();
  MemberRun run(s, "native", 0);
  REQUIRE(run.run(RunControl{}));
  const MemberResult m = run.result();
  CHECK(m.lost == 0);
  CHECK_FALSE(m.jammed);
  CHECK(m.reinserted > 20);
  const ProfileSums p = m.total();
  CHECK(p.discharged > 20);
  double counted = 0;
  for (const double c : p.count) counted += c;
  CHECK(counted > 0);
  // No grain, reinserted or not, presses into a hopper wall deeper than a contact does.
  const SiloGeometry g = silo_geometry(s);
  const GrainState& st = run.backend().state();
  double deepest = 0;
  for (const WallSegment& w : g.walls(false))
    for (std::size_t i = 0; i < st.size(); ++i) {
      const Vec2 c{st.x[i], st.y[i]}, ab = w.b - w.a;
      const double u = std::clamp(dot(c - w.a, ab) / dot(ab, ab), 0.0, 1.0);
      const Vec2 q = w.a + u * ab;
      deepest = std::max(deepest, st.radius[i] - std::hypot(c.x - q.x, c.y - q.y));
    }
  MESSAGE("deepest overlap with a wall at the end: ", deepest);
  CHECK(deepest < 0.01);
}

TEST_CASE("a_hopper_of_90_degrees_is_the_flat_silo_bit_for_bit") {
  const char* flat = R"({"silo": {"width": 12, "outlet": {"width": 5}}, "grains": {"count": 150},
    "filling": {"max_settle_time": 2}, "time": {"transient": 0.5, "duration": 0.5}, "ensemble": {"members": 1}})";
  const Scenario plain = parse_scenario(flat, "flat.json", {}), ninety = parse_scenario(flat, "flat.json", {"silo.hopper.angle=90"});
  MemberRun a(plain, "native", 0), b(ninety, "native", 0);
  REQUIRE(a.run(RunControl{}));
  REQUIRE(b.run(RunControl{}));
  const GrainState &sa = a.backend().state(), &sb = b.backend().state();
  REQUIRE(sa.size() == sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) CHECK(sa.x[i] == sb.x[i]);
}

TEST_SUITE_END();
