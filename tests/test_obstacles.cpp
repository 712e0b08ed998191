// Obstacles (silo.obstacles): fixed discs and plates in the silo. The scenario refuses one that
// reaches a wall or the base, naming it; the filling leaves room around each and keeps the grain
// count; a grain meets an obstacle as a wall of infinite mass (it rebounds straight with e_n, and
// slides down a tilted frictionless plate at g sin(theta)); a silo with an insert above the outlet
// flows around it and loses nothing.
#include <algorithm>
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

TEST_CASE("a_silo_with_a_plate_above_the_outlet_flows_around_it_and_loses_nothing") {
  const Scenario s = parse_scenario(kInsert, "insert.json", {R"(silo.obstacles=[{"from": [-3, 5], "to": [3, 5], "thickness": 0.5}])"});
  MemberRun run(s, "native", 0);
  REQUIRE(run.run(RunControl{}));
  CHECK(run.result().lost == 0);
  CHECK(run.result().total().discharged > 0);
  const GrainState& st = run.backend().state();
  double deepest = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double t = std::clamp(st.x[i], -3.0, 3.0);  // the plate's nearest point
    deepest = std::min(deepest, std::hypot(st.x[i] - t, st.y[i] - 5) - 0.25 - st.radius[i]);
  }
  CHECK(-deepest < 0.01);
}

const char* kPlate = R"(silo.obstacles=[{"from": [-3, 5], "to": [3, 5], "thickness": 0.5}])";

TEST_CASE("a_plate_obstacle_is_read_and_refused_where_it_cannot_stand") {
  const Scenario s = parse_scenario(kInsert, "insert.json", {kPlate});
  REQUIRE(s.silo.obstacles.size() == 1);
  const auto& o = s.silo.obstacles[0];
  CHECK_FALSE(o.is_disc());
  CHECK(o.radius == 0.25);
  const WallSegment w = silo_geometry(s).walls(false).back();
  CHECK((w.a.x == -3 && w.a.y == 5 && w.b.x == 3 && w.b.y == 5 && w.radius == 0.25));
  CHECK(parse_scenario(kInsert, "insert.json", {R"(silo.obstacles=[{"from": [-3, 5], "to": [3, 6]}])"}).silo.obstacles[0].radius == 0);
  CHECK(refused(R"(silo.obstacles=[{"from": [-3, 5], "to": [-3, 5]}])").find("has zero length") != std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"from": [-3, 5], "to": [10.5, 5]}])").find("silo.obstacles[0]' reaches the side walls") !=
        std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"from": [-3, 0.1], "to": [3, 5], "thickness": 0.5}])").find("reaches the base") !=
        std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"from": [-3, 5], "to": [3, 5], "x": 1}])").find("unknown field 'x'") != std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"from": [-3, 5], "to": 3}])").find("'silo.obstacles[0].to' must be [x, y]") != std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"from": [-3, 5]}])").find("needs 'to'") != std::string::npos);
  CHECK(refused(R"(silo.obstacles=[{"from": [-3, 5], "to": [3, 5], "thickness": -1}])").find("thickness") != std::string::npos);
  // Discs and plates together, any number.
  CHECK(parse_scenario(kInsert, "insert.json", {R"(silo.obstacles=[{"x": 0, "y": 9, "diameter": 2}, {"from": [-3, 5], "to": [3, 5]}])"})
            .silo.obstacles.size() == 2);
}

TEST_CASE("the_filling_leaves_room_around_a_plate_and_keeps_the_count") {
  const Scenario s = parse_scenario(kInsert, "insert.json", {kPlate});
  const SiloGeometry g = silo_geometry(s);
  Rng rng(4);
  const GrainState st = fill_silo(s, g, rng);
  REQUIRE(st.size() == 600);
  for (std::size_t i = 0; i < st.size(); ++i) {
    CHECK_FALSE(g.hits_obstacle(st.x[i], st.y[i], st.radius[i]));
    CHECK(st.y[i] + st.radius[i] <= initial_fill_top(s) + 1e-9);
  }
  // A grain's reach against the plate: through its side, past its round ends.
  CHECK(g.hits_obstacle(0, 5.7, 0.5));
  CHECK_FALSE(g.hits_obstacle(0, 5.8, 0.5));
  CHECK(g.hits_obstacle(3.7, 5, 0.5));
  CHECK_FALSE(g.hits_obstacle(3.8, 5, 0.5));
  CHECK(initial_fill_top(s) > initial_fill_top(parse_scenario(kInsert, "insert.json", {"silo.obstacles=null"})));
}

TEST_CASE("a_grain_on_a_plate_rebounds_and_slides_as_on_a_wall_of_infinite_mass") {
  ContactParams law;
  law.friction = 0;
  const double r = 0.5, v = 1;
  // The scenario's plate as the engine gets it: straight down onto its middle, back up at e_n v.
  const WallSegment plate = silo_geometry(parse_scenario(kInsert, "insert.json", {kPlate})).walls(false).back();
  auto b = native({{0, 5 + 0.25 + r + 1e-4, 0, -v, 0, r}}, law, 0, 1e-5, {plate});
  b->advance(2000);
  CHECK(b->state().vy[0] == doctest::Approx(0.9 * v).epsilon(2e-3));
  CHECK(b->state().vx[0] == 0);
  // Resting on a thin plate tilted 30 degrees, frictionless: it slides at g sin(30) = 1/2, so
  // 1/4 along the plate in 1 time unit from rest (at the overlap m g cos / k_n).
  const double c = std::cos(std::numbers::pi / 6), sn = std::sin(std::numbers::pi / 6);
  const WallSegment tilted = silo_geometry(parse_scenario(kInsert, "insert.json",
      {R"(silo.obstacles=[{"from": [-4, 8], "to": [4, 3.381197846482994]}])"})).walls(false).back();
  const double m = disc_mass(1, r), k = law.stiffness, overlap = m * c / k;
  const Vec2 on{-2 + (r - overlap) * sn, 8 - 2 * (sn / c) + (r - overlap) * c};  // above the point 2 along x
  auto slide = native({{on.x, on.y, 0, 0, 0, r}}, law, 1, 1e-5, {tilted});
  slide->advance(100000);
  const double along = (slide->state().x[0] - on.x) * c - (slide->state().y[0] - on.y) * sn;
  CHECK(along == doctest::Approx(0.25).epsilon(2e-3));
}

TEST_SUITE_END();
