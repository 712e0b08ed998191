// Scenario files: the paper's values as defaults, strict keys, errors that name the key.
#include <string>

#include <doctest/doctest.h>

#include "src/sim/scenario.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

// The message of the ScenarioError thrown for `json` (empty if none is thrown).
std::string error_of(const std::string& json, const std::vector<std::string>& sets = {}) {
  try {
    parse_scenario(json, "test.json", sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("defaults_are_the_papers_values") {
  const Scenario s = parse_scenario("{}", "empty.json");
  CHECK(s.silo.width == 40);
  CHECK(s.grains.count == 13200);
  CHECK(s.silo.fill_height == doctest::Approx(305).epsilon(0.01));  // the paper's H ~ 305
  CHECK(s.grains.polydispersity == 0.1);
  CHECK(s.contact.stiffness == 1e6);
  CHECK(s.contact.restitution == 0.9);
  CHECK(s.contact.friction == 0.4);
  CHECK(s.contact.tangential_damping_ratio == 1);
  CHECK(s.walls.friction == 0.4);  // walls default to the grain-grain law
  CHECK(s.time.dt == 1e-4);
  CHECK(s.time.sample_every == 100);
  CHECK(s.reinsertion.below == 6);
  CHECK(s.sampling.bin_width == 1);
  CHECK(s.ensemble.members == 50);
  CHECK(s.name == "empty");
}

TEST_CASE("eccentricity_by_e_or_by_s_are_the_same_outlet") {
  // e = (W - D)/2 - s
  const Scenario by_s = parse_scenario(R"({"silo": {"outlet": {"width": 14, "gap_to_right_wall": 0}}})", "s.json");
  CHECK(by_s.silo.outlet.center == 13);
  const Scenario by_e = parse_scenario(R"({"silo": {"outlet": {"width": 9, "center": 13}}})", "e.json");
  CHECK(by_e.silo.outlet.gap_to_right_wall == doctest::Approx(2.5));
  CHECK(by_e.resolved["silo"]["outlet"]["gap_to_right_wall"] == 2.5);
}

TEST_CASE("fill_height_sets_the_grain_count") {
  const Scenario s = parse_scenario(R"({"silo": {"fill_height": 305}})", "h.json");
  CHECK(std::abs(s.grains.count - 13200) < 50);
  CHECK(contains(error_of(R"({"silo": {"fill_height": 100}, "grains": {"count": 100}})"), "both given"));
}

TEST_CASE("malformed_json_is_reported_with_line_and_column") {
  const std::string msg = error_of("{\n  \"grains\": {\n    \"count\": 100,\n  }\n}");
  CHECK(contains(msg, "test.json:4:"));
  CHECK(contains(msg, "malformed JSON"));
}

TEST_CASE("misspelled_key_is_named_with_a_suggestion") {
  const std::string msg = error_of(R"({"silo": {"outlet": {"widht": 10}}})");
  CHECK(contains(msg, "unknown key 'silo.outlet.widht'"));
  CHECK(contains(msg, "did you mean 'silo.outlet.width'"));
  // A right name in the wrong section.
  CHECK(contains(error_of(R"({"contact": {"count": 10}})"), "did you mean 'grains.count'"));
  CHECK(contains(error_of(R"({"nonsense_key": 1})"), "unknown key 'nonsense_key'"));
}

TEST_CASE("wrong_types_and_ranges_name_the_key") {
  CHECK(contains(error_of(R"({"grains": {"count": "many"}})"), "'grains.count' must be an integer"));
  CHECK(contains(error_of(R"({"grains": {"count": 10.5}})"), "'grains.count' must be an integer"));
  CHECK(contains(error_of(R"({"contact": {"restitution": 1.5}})"), "'contact.restitution' must be in (0, 1]"));
  CHECK(contains(error_of(R"({"contact": {"restitution": 0}})"), "'contact.restitution' must be in (0, 1]"));
  CHECK(contains(error_of(R"({"contact": {"friction": -0.1}})"), "'contact.friction' must be >= 0"));
  CHECK(contains(error_of(R"({"grains": {"diameter": -1}})"), "'grains.diameter' must be > 0"));
  CHECK(contains(error_of(R"({"silo": 3})"), "'silo' must be an object"));
  CHECK(contains(error_of(R"({"walls": {"friction": -1}})"), "'walls.friction' must be >= 0"));
  CHECK(contains(error_of(R"([1, 2])"), "must be a JSON object"));
  CHECK(contains(error_of(R"({"gravity": 1, "gravity": 2})"), "'gravity' appears twice"));
}

TEST_CASE("impossible_geometry_is_refused") {
  CHECK(contains(error_of(R"({"silo": {"outlet": {"width": 50}}})"), "wider than the silo"));
  CHECK(contains(error_of(R"({"silo": {"outlet": {"width": 10, "center": 16}}})"), "outside the base"));
  CHECK(contains(error_of(R"({"silo": {"outlet": {"gap_to_right_wall": -1}}})"), "must be >= 0"));
  CHECK(contains(error_of(R"({"silo": {"outlet": {"center": 1, "gap_to_right_wall": 1}}})"), "both given"));
  // Found by the fuzzer: a silo 4e17 wide reached the filling, whose row count overflowed an int.
  CHECK(contains(error_of(R"({"silo": {"width": 409007199254740993}})"), "'silo.width' must be in (0, 1e+06]"));
  CHECK(contains(error_of(R"({"silo": {"fill_height": 1e12}})"), "at most 1e9 are allowed"));
  CHECK(error_of(R"({"silo": {"width": 1e6, "outlet": {"width": 10}}, "grains": {"count": 1000}})").empty());
}

TEST_CASE("unstable_time_step_is_refused") {
  const std::string msg = error_of(R"({"time": {"dt": 0.01}})");
  CHECK(contains(msg, "'time.dt'"));
  CHECK(contains(msg, "stability bound"));
  CHECK(error_of(R"({"time": {"dt": 1e-4}})").empty());
}

TEST_CASE("command_line_overrides_apply_and_are_checked") {
  const Scenario s = parse_scenario("{}", "x.json", {"grains.count=2000", "time.duration=5", "name=custom"});
  CHECK(s.grains.count == 2000);
  CHECK(s.time.duration == 5);
  CHECK(s.name == "custom");
  CHECK(contains(error_of("{}", {"grains.cuont=5"}), "did you mean 'grains.count'"));
  CHECK(contains(error_of("{}", {"grains.count"}), "expected KEY=VALUE"));
  CHECK(contains(error_of("{}", {"grains.count=lots"}), "'grains.count' must be an integer"));
}

TEST_CASE("a_silo_that_can_give_no_result_is_refused_and_a_pointless_one_warned_about") {
  CHECK(contains(error_of(R"({"gravity": 0})"), "key 'gravity' is 0 in a silo with an open outlet"));
  CHECK(error_of(R"({"gravity": 0, "effects": {"outlet": false}})").empty());  // a closed box may float
  CHECK(contains(error_of(R"({"silo": {"width": 20, "outlet": {"width": 20}}})"), "key 'silo.outlet.width' = silo.width"));
  CHECK(contains(error_of(R"({"silo": {"outlet": {"width": 0.5}}})"), "narrower than the smallest grain (d(1 - p) = 0.9)"));
  CHECK(contains(error_of(R"({"time": {"duration": 0}})"), "key 'time.duration' = 0 is shorter than one snapshot"));
  CHECK(error_of(R"({"time": {"duration": 0}, "effects": {"sampling": false}})").empty());
  const Scenario high = parse_scenario(R"({"sampling": {"profile_height": 1000}})", "high.json");
  REQUIRE(high.warnings.size() == 1);
  CHECK(contains(high.warnings[0], "sampling.profile_height = 1000 lies above the fill"));
}

TEST_CASE("a_scenario_name_that_is_not_a_plain_folder_name_is_refused") {
  for (const char* bad : {"../../escaped", "a/b", "..", "back\\\\slash", "tab\\there"})
    CHECK(contains(error_of(std::string(R"({"name": ")") + bad + "\"}"), "key 'name'"));
  CHECK(error_of(R"({"name": "paper_D10 e0-v2.1"})").empty());
}

TEST_CASE("a_scene_grain_overlapping_a_wall_is_refused_naming_the_grain_and_the_wall") {
  const std::string box = R"("box": {"left": -2, "right": 2, "bottom": 0, "top": 4})";
  CHECK(contains(error_of(R"({"gravity": 0, "scene": {"grains": [{"x": 0, "y": 2}, {"x": 0, "y": 0.1, "id": 7}], )" + box + "}}"),
                 "scene.grains[1] (id 7) overlaps scene.box's bottom by 0.4"));
  CHECK(contains(error_of(R"({"gravity": 0, "scene": {"grains": [{"x": 1, "y": 1}], "walls": [{"from": [0, 1.2], "to": [3, 1.2]}]}})"),
                 "overlaps scene.walls[0]"));
  CHECK(error_of(R"({"gravity": 0, "scene": {"grains": [{"x": 0, "y": 0.5}], )" + box + "}}").empty());  // touching is fine
}

TEST_SUITE_END();
