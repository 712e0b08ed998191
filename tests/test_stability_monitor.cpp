// The run-time stability monitor stops a run that went wrong, naming the step, the grain and the
// cause, and keeps the last state that passed; it stays silent on a healthy run.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <doctest/doctest.h>

#include "src/sim/member_run.h"
#include "src/sim/stability_monitor.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;
using namespace silo::test;

namespace {

Scenario tiny_silo(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {"silo.width=10", "silo.outlet.width=4", "grains.count=100", "ensemble.members=1",
                                   "filling.max_settle_time=1", "time.transient=0.5", "time.duration=0.5"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return parse_scenario("{}", "tiny.json", sets);
}

std::string failure_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InstabilityError& e) {
    return e.what();
  }
  return "";
}

const std::vector<WallSegment> kBox = {{{-5, 0}, {5, 0}}, {{-5, 0}, {-5, 50}}, {{5, 0}, {5, 50}}};

}  // namespace

TEST_CASE("a_healthy_run_passes_every_check") {
  const Scenario s = tiny_silo();
  MemberRun run(s, "native", 0);
  CHECK(run.run(RunControl{}));
  CHECK(run.result().lost == 0);
}

TEST_CASE("a_time_step_far_above_the_bound_is_stopped_with_step_grain_and_cause") {
  Scenario s = tiny_silo();
  s.time.dt *= 30;  // what the loader would refuse: the monitor must catch it at run time
  const std::string dir = test::scratch_path("monitor_blowup");
  std::filesystem::remove_all(dir);
  RunControl c;
  c.failure_path = dir + "/last_good.csv";
  MemberRun run(s, "native", 0);
  const std::string what = failure_of([&] { run.run(c); });
  MESSAGE(what);
  CHECK(what.find("at step ") != std::string::npos);
  CHECK(what.find("grain ") != std::string::npos);
  CHECK(what.find("last good state") != std::string::npos);
  // The last good state is on disk: one header line, one column header, one row per grain.
  std::ifstream in(c.failure_path);
  REQUIRE(in);
  std::string line;
  int rows = 0;
  std::getline(in, line);
  CHECK(line.find("# last state that passed") == 0);
  std::getline(in, line);
  CHECK(line == "id,x,y,vx,vy,omega,radius,mass");
  while (std::getline(in, line)) ++rows;
  CHECK(rows == s.grains.count);
  std::filesystem::remove_all(dir);
}

TEST_CASE("an_overlap_beyond_a_quarter_radius_is_reported_with_both_grains") {
  ContactParams p;
  auto b = native({{0, 5, 0, 0, 0, 0.5}, {0.7, 5, 0, 0, 0, 0.5}}, p, 0, 1e-5, kBox);  // overlap 0.3
  SceneEvents events(SiloGeometry{}, 6, 1e-5, 0, 1);
  StabilityMonitor monitor(0.5, 0);
  const std::string what = failure_of([&] { monitor.check(*b, &events, 7); });
  CHECK(what.find("at step 7") != std::string::npos);
  CHECK(what.find("grain 0 overlaps grain 1") != std::string::npos);
}

TEST_CASE("a_non_finite_state_is_reported_with_the_grain") {
  ContactParams p;
  auto b = native({{0, 5, 0, 0, 0, 0.5}, {2, 5, 0, 0, 0, 0.5}}, p, 0, 1e-5, kBox);
  SceneEvents events(SiloGeometry{}, 6, 1e-5, 0, 1);
  StabilityMonitor monitor(0.5, 0);
  monitor.check(*b, &events, 1);
  b->state().vy[index_of(b->state(), 1)] = NAN;
  CHECK(failure_of([&] { monitor.check(*b, &events, 2); }).find("grain 1 has a non-finite") != std::string::npos);
  CHECK(monitor.last_good_step() == 1);
}

TEST_CASE("a_grain_through_a_side_wall_is_reported_with_the_wall") {
  SiloGeometry g;
  g.width = 10, g.outlet_left = -2, g.outlet_right = 2;
  SceneEvents events(g, 6, 1e-3, 1, 1);
  ContactParams p;
  // The grain's centre ends this step past the right wall, x_old = x - dt vx inside.
  auto b = native({{5.05, 5, 100, 0, 0, 0.5}}, p, 1, 1e-3, kBox);
  events.after_drift(b->state());
  StabilityMonitor monitor(0.5, 1);
  CHECK(failure_of([&] { monitor.check(*b, &events, 3); }).find("grain 0 passed through the right wall") != std::string::npos);
}

TEST_CASE("energy_gained_without_input_is_reported_and_reinsertion_is_not_mistaken_for_it") {
  ContactParams p;
  auto b = native({{0, 5, 0, 0, 0, 0.5}, {2, 5, 0, 0, 0, 0.5}}, p, 1, 1e-4, kBox);
  SceneEvents events(SiloGeometry{}, 6, 1e-4, 1, 1);
  StabilityMonitor monitor(0.5, 1);
  monitor.check(*b, &events, 0);
  // Reinsertion lifts grains: an energy input the monitor is told about.
  events.energy_added += 10 * b->state().mass[0];
  b->state().y[0] += 10;
  CHECK_NOTHROW(monitor.check(*b, &events, 1));
  // A kick nobody accounts for is an instability, and the fastest grain is named.
  b->state().vx[index_of(b->state(), 1)] = 3;
  const std::string what = failure_of([&] { monitor.check(*b, &events, 2); });
  CHECK(what.find("mechanical energy grew") != std::string::npos);
  CHECK(what.find("fastest grain 1") != std::string::npos);
}

TEST_SUITE_END();
