// Simulate only the effects a scene calls for: each effect switched off gives exactly the
// trajectory of the effect on with a zero coefficient (the force loop compiled without it does
// the same arithmetic minus the zero terms), a scene without rotation never touches angular
// state, sampling changes nothing it does not sample, and stated effects must agree with their
// parameters.
#include <doctest/doctest.h>

#include "native_backend/native_backend.h"
#include "src/sim/explicit_scene.h"
#include "src/sim/filling.h"
#include "src/sim/member_run.h"
#include "src/sim/results.h"
#include "src/sim/scenario.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

// A closed 12-wide silo of 150 grains from the scenario's filling, advanced 3000 steps with the
// given effects; returns the final state.
GrainState run_closed(const Scenario& s, const Effects& effects) {
  const SiloGeometry g = silo_geometry(s);
  Rng rng(11);
  GrainState grains = fill_silo(s, g, rng);
  for (std::size_t i = 0; i < grains.size(); ++i) grains.omega[i] = 0.5 * rng.uniform(-1, 1);  // spins to start with
  NativeBackend b(std::move(grains), BackendConfig{s.contact, s.walls, s.gravity, s.time.dt, effects, {}}, g.walls(true), nullptr);
  b.advance(3000);
  return b.state();
}

Scenario small(const std::vector<std::string>& sets) {
  std::vector<std::string> all = {"silo.width=12", "silo.outlet.width=4", "grains.count=150"};
  all.insert(all.end(), sets.begin(), sets.end());
  return parse_scenario("{}", "effects.json", all);
}

void check_identical(const GrainState& a, const GrainState& b) {
  CHECK(a.x == b.x);  // every value, bit for bit
  CHECK(a.y == b.y);
  CHECK(a.vx == b.vx);
  CHECK(a.vy == b.vy);
  CHECK(a.omega == b.omega);
  CHECK(a.id == b.id);
}

Effects all_on() { return Effects{}; }

}  // namespace

TEST_CASE("each_effect_switched_off_gives_the_trajectory_of_its_zero_coefficient_bit_for_bit") {
  SUBCASE("normal damping (and with it the tangential force): restitution 1") {
    const Scenario s = small({"contact.restitution=1"});
    REQUIRE_FALSE(s.effects.normal_damping);
    REQUIRE_FALSE(s.effects.friction);
    check_identical(run_closed(s, s.effects), run_closed(s, all_on()));
  }
  SUBCASE("friction: mu = 0") {
    const Scenario s = small({"contact.friction=0"});
    REQUIRE_FALSE(s.effects.friction);
    Effects spin = s.effects;
    spin.rotation = true;  // friction off alone
    check_identical(run_closed(s, spin), run_closed(s, all_on()));
    check_identical(run_closed(s, s.effects), run_closed(s, all_on()));  // and rotation off too
  }
  SUBCASE("gravity: g = 0") {
    const Scenario s = small({"gravity=0", "effects.outlet=false"});
    REQUIRE_FALSE(s.effects.gravity);
    check_identical(run_closed(s, s.effects), run_closed(s, all_on()));
  }
  SUBCASE("polydispersity: equal grains") {
    const Scenario s = small({"grains.polydispersity=0"});
    REQUIRE_FALSE(s.effects.polydispersity);
    check_identical(run_closed(s, s.effects), run_closed(s, all_on()));
  }
}

TEST_CASE("a_scene_without_rotation_never_touches_angular_state") {
  // Grains that slide without spinning (friction on, rotation off): their spins, even nonzero
  // ones, stay exactly as given, and no torque array exists.
  const Scenario s = parse_scenario(R"({"effects": {"rotation": false}, "time": {"duration": 0.5},
    "scene": {"walls": [{"from": [-5, 0], "to": [5, 0]}],
              "grains": [{"x": 0, "y": 0.5, "vx": 1, "omega": 3}, {"x": 1.2, "y": 2, "vx": -1, "omega": -2}]}})", "slide.json");
  REQUIRE(s.effects.friction);
  REQUIRE_FALSE(s.effects.rotation);
  NativeBackend b(scene_grains(s), BackendConfig{s.contact, s.walls, s.gravity, s.time.dt, s.effects, {}},
                  {{{-5, 0}, {5, 0}}}, nullptr);
  b.advance(5000);
  CHECK(b.torque().empty());
  for (std::size_t i = 0; i < 2; ++i) CHECK(b.state().omega[i] == (b.state().id[i] == 0 ? 3.0 : -2.0));
  CHECK(b.state().vx[0] != 1.0);  // ... while friction did act on the translation
}

TEST_CASE("sampling_off_changes_nothing_but_the_profile") {
  const Scenario on = small({"ensemble.members=1", "filling.max_settle_time=0.5", "time.transient=0.2", "time.duration=0.5"});
  const Scenario off = small({"ensemble.members=1", "filling.max_settle_time=0.5", "time.transient=0.2", "time.duration=0.5",
                              "effects.sampling=false"});
  MemberRun a(on, "native", 0), b(off, "native", 0);
  REQUIRE(a.run(RunControl{}));
  REQUIRE(b.run(RunControl{}));
  check_identical(a.backend().state(), b.backend().state());
  CHECK(a.result().total().discharged == b.result().total().discharged);
  CHECK(a.result().total().snapshots > 0);
  CHECK(b.result().total().snapshots == 0);  // nothing sampled
}

TEST_CASE("a_closed_outlet_discharges_nothing_and_no_reinsertion_drains_the_silo") {
  const std::vector<std::string> base = {"ensemble.members=1", "filling.max_settle_time=1", "time.transient=0.5", "time.duration=2"};
  auto with = [&](const std::string& extra) {
    auto v = base;
    v.push_back(extra);
    return small(v);
  };
  MemberRun closed(with("effects.outlet=false"), "native", 0);
  REQUIRE(closed.run(RunControl{}));
  CHECK(closed.result().total().discharged == 0);
  CHECK_FALSE(closed.result().jammed);  // a closed silo is not a jam
  const Scenario drain = small({"ensemble.members=1", "filling.max_settle_time=1", "time.transient=0.5", "time.duration=5",
                                 "silo.outlet.width=6", "effects.reinsertion=false"});
  MemberRun draining(drain, "native", 0);
  REQUIRE(draining.run(RunControl{}));
  CHECK(draining.result().reinserted == 0);
  CHECK(draining.result().removed > 20);
  CHECK(draining.backend().state().size() == 150 - static_cast<std::size_t>(draining.result().removed));
}

TEST_CASE("stated_effects_must_agree_with_their_parameters") {
  auto refusal = [](const std::vector<std::string>& sets) {
    try {
      parse_scenario("{}", "x.json", sets);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(refusal({"effects.gravity=true", "gravity=0"}).find("'effects.gravity' is on, but gravity is 0") != std::string::npos);
  CHECK(refusal({"effects.friction=false", "contact.friction=0.3"}).find("'contact.friction' is given for it") != std::string::npos);
  CHECK(refusal({"effects.friction=true", "contact.restitution=1"}).find("no tangential force") != std::string::npos);
  CHECK(refusal({"effects.rotation=true", "contact.friction=0"}).find("nothing exerts a torque") != std::string::npos);
  CHECK(refusal({"effects.normal_damping=true", "contact.restitution=1", "walls.restitution=1"}).find("no damping") != std::string::npos);
  CHECK(refusal({"effects.walls=false"}).find("the silo is its walls") != std::string::npos);
  CHECK(refusal({"effects.polydispersity=true", "grains.polydispersity=0"}).find("same diameter") != std::string::npos);
  CHECK_THROWS_WITH_AS(parse_scenario(R"({"effects": {"polydispersity": false}, "scene": {"grains": [
      {"x": 0, "y": 1}, {"x": 2, "y": 1, "diameter": 0.8}]}})", "x.json"),
                       doctest::Contains("differ in diameter"), ScenarioError);
  // Off, an effect's coefficient is written as its neutral value: what is written is what ran.
  const Scenario s = parse_scenario("{}", "x.json", {"effects.friction=false"});
  CHECK(s.contact.friction == 0);
  CHECK(s.resolved["contact"]["friction"] == 0);
  CHECK(s.resolved["effects"]["rotation"] == false);
  EnsembleResult e;
  CHECK(make_summary(s, "native", e, 1)["effects"]["friction"] == false);
}

TEST_SUITE_END();
