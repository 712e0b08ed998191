// Explicit scenes: grains placed by hand between walls or in a box; bad scenes are refused with
// the field named; the trajectory files say what happened, row for row.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "src/sim/explicit_scene.h"
#include "src/sim/scenario.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

std::string refusal(const std::string& json) {
  try {
    parse_scenario(json, "scene.json");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST_CASE("a_scene_is_refused_with_the_field_and_the_reason") {
  const std::string grain = R"({"x": 0, "y": 1})";
  auto scene = [&](const std::string& body, const std::string& extra = "") {
    return "{" + extra + R"("scene": {)" + body + "}}";
  };
  CHECK(refusal(scene(R"("grains": [{"x": 0, "y": 1, "vz": 2}])")).find("unknown field 'vz' in 'scene.grains[0]' (did you mean 'vx'?)") != std::string::npos);
  CHECK(refusal(scene(R"("grains": [{"x": 0}])")).find("'scene.grains[0]' needs 'y'") != std::string::npos);
  CHECK(refusal(scene(R"("grains": [])")).find("at least one grain") != std::string::npos);
  CHECK(refusal(scene(R"("grains": [{"x": 0, "y": 1, "id": 3}, {"x": 2, "y": 1, "id": 3}])")).find("= 3 is used twice") != std::string::npos);
  CHECK(refusal(scene(R"("grains": [)" + grain + R"(], "walls": [{"from": [1, 1], "to": [1, 1]}])")).find("zero length") != std::string::npos);
  CHECK(refusal(scene(R"("grains": [)" + grain + R"(], "walls": [{"from": [1], "to": [1, 2]}])")).find("must be a point [x, y]") != std::string::npos);
  CHECK(refusal(scene(R"("grains": [)" + grain + R"(], "box": {"left": -1, "right": 1, "bottom": 0})")).find("needs all four") != std::string::npos);
  CHECK(refusal(scene(R"("grains": [{"x": 5, "y": 1}], "box": {"left": -1, "right": 1, "bottom": 0, "top": 3})")).find("outside scene.box") != std::string::npos);
  CHECK(refusal(scene(R"("grains": [)" + grain + "]", R"("silo": {"width": 20}, )")).find("'silo.width' belongs to the silo protocol") != std::string::npos);
  CHECK(refusal(scene(R"("grains": [{"x": 0, "y": 1, "diameter": -1}])")).find("scene.grains[0].diameter") != std::string::npos);
  CHECK(refusal(scene(R"("grains": [{"x": 0, "y": 1, "vx": 1e4}], "walls": [{"from": [-5, 0], "to": [5, 0]}])")).find("smallest radii per step") != std::string::npos);
}

TEST_CASE("grains_in_a_box_without_gravity_or_damping_keep_their_energy_and_stay_inside") {
  // At dt = 1e-5 (~200 steps per contact) each collision changes the energy by ~1e-5 of itself.
  const Scenario s = parse_scenario(R"({"gravity": 0, "contact": {"restitution": 1}, "time": {"duration": 5, "dt": 1e-5},
    "scene": {"box": {"left": -3, "right": 3, "bottom": 0, "top": 4},
              "grains": [{"x": -1, "y": 1, "vx": 2, "vy": 1.3}, {"x": 1, "y": 2, "vx": -1, "vy": 0.4, "diameter": 0.8},
                         {"x": 0, "y": 3, "vx": 0.3, "vy": -2, "diameter": 1.2}]}})", "box.json");
  REQUIRE(s.scene.walls.size() == 4);
  const SceneResult r = run_explicit_scene(s, "native", {});
  MESSAGE("energy " << r.energy_initial << " -> " << r.energy_final);
  CHECK(r.energy_final == doctest::Approx(r.energy_initial).epsilon(1e-3));
  for (std::size_t i = 0; i < r.final_state.size(); ++i) {
    CHECK(std::fabs(r.final_state.x[i]) < 3);
    CHECK(r.final_state.y[i] > 0);
    CHECK(r.final_state.y[i] < 4);
  }
}

TEST_CASE("a_wall_at_any_angle_reflects_a_grain_about_its_normal") {
  // A 30-degree ramp; a frictionless elastic disc hitting it along the normal comes straight back.
  const double c = std::cos(M_PI / 6), sn = std::sin(M_PI / 6);
  std::ostringstream j;
  j.precision(17);
  j << R"({"gravity": 0, "contact": {"restitution": 1, "friction": 0}, "time": {"duration": 0.02, "dt": 1e-5},)"
    << R"("scene": {"walls": [{"from": [)" << -5 * c << "," << -5 * sn << "],\"to\": [" << 5 * c << "," << 5 * sn << "]}],"
    << R"("grains": [{"x": )" << -sn * 0.505 << ",\"y\": " << c * 0.505 << ",\"vx\": " << sn << ",\"vy\": " << -c << "}]}}";
  const SceneResult r = run_explicit_scene(parse_scenario(j.str(), "ramp.json"), "native", {});
  // Straight back along the normal (exactly: no tangential force), at the incoming speed up to the
  // integrator's restitution error (~1e-5 at 280 steps per contact).
  const double vx = r.final_state.vx[0], vy = r.final_state.vy[0];
  CHECK(std::fabs(vx * c + vy * sn) < 1e-12);  // no component along the ramp
  CHECK(std::hypot(vx, vy) == doctest::Approx(1).epsilon(1e-4));
  CHECK(vy > 0);
}

TEST_CASE("the_trajectory_records_every_grain_and_every_contact_consistently") {
  // Two unit discs stacked on a floor at their equilibrium overlaps (2 m g / k and m g / k):
  // the contacts hold all along and carry 2 m g and m g.
  const double m = disc_mass(1, 0.5), k = 1e6, y1 = 0.5 - 2 * m / k, y2 = y1 + 1 - m / k;
  std::ostringstream j;
  j.precision(17);
  j << R"({"time": {"duration": 0.01}, "scene": {"walls": [{"from": [-5, 0], "to": [5, 0]}], "grains": [)"
    << R"({"x": 0, "y": )" << y1 << R"(, "id": 10}, {"x": 0, "y": )" << y2 << R"(, "id": 20}]}})";
  const Scenario s = parse_scenario(j.str(), "stack.json");
  const std::string path = test::scratch_path("trajectory_rows.csv");
  run_explicit_scene(s, "native", {path, 10});
  const auto grains = lines(path), contacts = lines(path + ".contacts");
  CHECK(!std::filesystem::exists(path + ".tmp"));  // renamed into place
  REQUIRE(grains.size() == 1 + 2 * 11);  // header, 2 grains at t = 0 and at 10 records
  CHECK(grains[0] == "time,id,x,y,vx,vy,omega,contacts");
  CHECK(contacts[0] == "time,id,partner,wall,overlap,normal_force,tangential_force,nx,ny");
  REQUIRE(contacts.size() == 1 + 2 * 11);  // each record: the pair and the floor contact
  for (std::size_t r = 1; r < grains.size(); ++r) {
    const std::string id = grains[r].substr(grains[r].find(',') + 1, 2);
    CHECK(grains[r].substr(grains[r].rfind(',') + 1) == (id == "10" ? "2" : "1"));  // contacts per grain
  }
  for (std::size_t r = 1; r < contacts.size(); ++r) {
    std::stringstream f(contacts[r]);
    std::vector<double> v;
    for (std::string cell; std::getline(f, cell, ',');) v.push_back(std::stod(cell));
    CAPTURE(contacts[r]);
    if (v[2] >= 0) {  // the pair: 10 below 20, normal up
      CHECK(v[1] + v[2] == 30);
      CHECK(v[3] == -1);
      CHECK(std::fabs(v[8]) == doctest::Approx(1).epsilon(1e-12));
      CHECK(v[5] == doctest::Approx(m).epsilon(1e-6));      // the upper disc's weight
      CHECK(v[4] == doctest::Approx(m / k).epsilon(1e-6));
    } else {          // the floor under 10: wall 0, normal down
      CHECK(v[1] == 10);
      CHECK(v[3] == 0);
      CHECK(v[8] == doctest::Approx(-1));
      CHECK(v[5] == doctest::Approx(2 * m).epsilon(1e-6));  // both weights
    }
    CHECK(std::fabs(v[6]) < 1e-12);  // no tangential force
  }
  std::filesystem::remove(path);
  std::filesystem::remove(path + ".contacts");
}

TEST_SUITE_END();
