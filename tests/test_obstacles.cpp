// Obstacles (silo.obstacles): fixed discs in the silo. The scenario refuses one that reaches a
// wall or the base, naming it; the filling leaves room around each and keeps the grain count; a
// grain meets an obstacle as a wall of infinite mass (it rebounds straight with e_n); a silo
// with an insert above the outlet flows around it and loses nothing.
#include <cmath>

#include <doctest/doctest.h>

#include "src/sim/filling.h"
#include "src/sim/member_run.h"
#include "src/sim/scenario.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;
using namespace silo::test;

namespace {

const char* kInsert = R"({"silo": {"width": 20, "outlet": {"width": 6}, "obstacles": [{"x": 0, "y": 4, "diameter": 3}]},
  "grains": {"count": 600}, "filling": {"max_settle_time": 4}, "time": {"transient": 2, "duration": 3},
  "ensemble": {"members": 1}})";

std::string refused(const std::string& set) {
  try {
    parse_scenario(kInsert, "insert.json", {set});
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("an_obstacle_reaching_a_wall_or_the_base_is_refused_naming_it") {
  CHECK(refused(R"(silo.obstacles=[{"x": 9, "y": 4, "diameter": 3}])").find("silo.obstacles[0]' reaches the side walls") != std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"x": 0, "y": 1, "diameter": 3}])").find("silo.obstacles[0]' reaches the base") != std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"x": 0, "y": 4, "diameter": 0}])").find("silo.obstacles[0].diameter") != std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"x": 0, "y": 4, "radius": 1}])").find("unknown field 'radius'") != std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"x": 0, "y": 4}])").find("needs 'diameter'") != std::string::npos);
}

TEST_CASE("the_filling_leaves_room_around_an_obstacle_and_keeps_the_count") {
  const Scenario s = parse_scenario(kInsert, "insert.json", {});
  const SiloGeometry g = silo_geometry(s);
  REQUIRE(g.walls(false).back().radius == 1.5);  // the obstacle, a disc wall
  for (const bool poured : {false, true}) {
    CAPTURE(poured);
    Scenario t = s;
    t.filling.poured = poured;
    Rng rng(4);
    const GrainState st = fill_silo(t, g, rng);
    REQUIRE(st.size() == 600);
    double top = 0;
    for (std::size_t i = 0; i < st.size(); ++i) {
      CHECK_FALSE(g.hits_obstacle(st.x[i], st.y[i], st.radius[i]));
      top = std::max(top, st.y[i] + st.radius[i]);
    }
    CHECK(top <= initial_fill_top(t) + 1e-9);
  }
  // The lattice rises by the rows an obstacle takes (a wide one: some 40 sites).
  const Scenario wide = parse_scenario(kInsert, "insert.json", {R"(silo.obstacles=[{"x": 0, "y": 6, "diameter": 8}])"});
  CHECK(initial_fill_top(wide) > initial_fill_top(parse_scenario(kInsert, "insert.json", {"silo.obstacles=null"})) + 1);
  Rng rng(4);
  const GrainState st = fill_silo(wide, silo_geometry(wide), rng);
  for (std::size_t i = 0; i < st.size(); ++i) CHECK(st.y[i] + st.radius[i] <= initial_fill_top(wide) + 1e-9);
}

TEST_CASE("a_grain_rebounds_off_an_obstacle_as_off_a_wall_of_infinite_mass") {
  ContactParams law;
  law.friction = 0;
  const double r = 0.5, v = 1;
  // Straight down onto the top of a fixed disc of radius 1 at the origin: back up at e_n v.
  auto b = native({{0, 1 + r + 1e-4, 0, -v, 0, r}}, law, 0, 1e-5, {{{0, 0}, {0, 0}, 1.0}});
  b->advance(2000);
  const GrainState& s = b->state();
  CHECK(s.vy[0] == doctest::Approx(0.9 * v).epsilon(2e-3));
  CHECK(s.vx[0] == 0);
  CHECK(s.x[0] == 0);
}

TEST_CASE("a_silo_with_an_insert_above_the_outlet_flows_around_it_and_loses_nothing") {
  const Scenario s = parse_scenario(kInsert, "insert.json", {});
  MemberRun run(s, "native", 0);
  REQUIRE(run.run(RunControl{}));
  const MemberResult m = run.result();
  CHECK(m.lost == 0);
  CHECK(m.total().discharged > 0);
  const SiloGeometry g = silo_geometry(s);
  const GrainState& st = run.backend().state();
  double deepest = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double gap = std::hypot(st.x[i], st.y[i] - 4) - 1.5 - st.radius[i];
    deepest = std::min(deepest, gap);
  }
  MESSAGE("deepest overlap with the obstacle at the end: ", -deepest);
  CHECK(-deepest < 0.01);
}

TEST_SUITE_END();
