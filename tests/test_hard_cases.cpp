// Hard cases: every scenario in scenarios/hard/ runs stable and gives what physics says, and the
// geometric corner cases (a grain on an outlet corner, grains at the foot of a side wall) behave.
#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>

#include <thread>

#include <doctest/doctest.h>

#include "src/sim/explicit_scene.h"
#include "src/sim/filling.h"
#include "src/sim/member_run.h"
#include "src/sim/results.h"
#include "src/sim/scenario.h"
#include "src/core/time_step.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;
using namespace silo::test;

namespace {

Scenario hard(const std::string& name, const std::vector<std::string>& sets = {}) {
  return load_scenario(std::string(SILO_SOURCE_DIR) + "/scenarios/hard/" + name + ".json", sets);
}

// The same scenario for a backend: box2d takes it as it is; Box2D's rigid solver has no contact
// time to resolve and runs at its own, larger step.
Scenario hard_on(const std::string& name, const std::string& backend) {
  if (backend != "box2d_rigid") return hard(name);
  return load_scenario(std::string(SILO_SOURCE_DIR) + "/scenarios/hard/" + name + ".json", {"time.dt=0.002"}, Solver::Rigid);
}

// Runs member 0 to the end (the stability monitor is on: an instability throws).
MemberResult run(const Scenario& s, GrainState* final_state = nullptr, const std::string& backend = "native") {
  MemberRun r(s, backend, 0);
  REQUIRE(r.run(RunControl{}));
  if (final_state) *final_state = r.backend().state();
  return r.result();
}

double rate(const MemberResult& m) {
  const ProfileSums t = m.total();
  return t.discharged / t.duration;
}

double mechanical_energy(Backend& b, double g) {
  return kinetic_energy(b.state()) + gravitational_energy(b.state(), g) + b.elastic_energy();
}

double total_mass(const GrainState& s) { return std::accumulate(s.mass.begin(), s.mass.end(), 0.0); }

double centre_of_mass_y(const GrainState& s) {
  double my = 0;
  for (std::size_t i = 0; i < s.size(); ++i) my += s.mass[i] * s.y[i];
  return my / total_mass(s);
}

// Bond-orientational order |<psi_6>| over grains with neighbours within 1.2 mean diameters:
// 1 for a perfect triangular packing, ~0.2-0.4 for a disordered one.
double hexatic_order(const GrainState& s, double d) {
  double sum = 0;
  int counted = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    std::complex<double> psi = 0;
    int k = 0;
    for (std::size_t j = 0; j < s.size(); ++j) {
      const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
      if (j == i || dx * dx + dy * dy > 1.44 * d * d) continue;
      psi += std::polar(1.0, 6 * std::atan2(dy, dx));
      ++k;
    }
    if (k >= 4) sum += std::abs(psi) / k, ++counted;
  }
  return counted ? sum / counted : 0;
}

}  // namespace

// Largest |E(t) - E(0)| over 3 time units in the closed silo, E = kinetic + gravitational + elastic.
double energy_error_closed_silo(const Scenario& s, double dt) {
  Scenario fine = s;
  fine.time.dt = dt;
  SiloSetup silo = make_silo(fine, "native", 3);
  Backend& b = *silo.backend;
  const double e0 = mechanical_energy(b, s.gravity);
  double worst = 0;
  const long steps = std::lround(3 / dt);
  for (int k = 0; k < 30; ++k) {
    b.advance(steps / 30);
    worst = std::max(worst, std::fabs(mechanical_energy(b, s.gravity) - e0));
  }
  for (double w : b.state().omega) REQUIRE(w == 0.0);  // gamma_t = gamma_n = 0: no tangential force
  return worst;
}

TEST_CASE("restitution_1_conserves_energy_to_the_integrator_error_and_never_spins_a_grain") {
  const Scenario s = hard("restitution_1");
  const double scale = s.grains.count * disc_mass(1, 0.5) * s.gravity * s.grains.diameter;  // N m g d
  const double coarse = energy_error_closed_silo(s, s.time.dt), fine = energy_error_closed_silo(s, s.time.dt / 2);
  MESSAGE("largest energy error: " << coarse / scale << " N m g d at dt, " << fine / scale << " at dt/2");
  // Grains fall from the lattice and collide at up to ~5 sqrt(g d); each contact that begins
  // inside a step costs O(dt) of its energy (docs/USER_GUIDE.md, 'Time step'), so the error falls with dt.
  CHECK(coarse < 3e-3 * scale);
  CHECK(fine < 0.5 * coarse);
  CHECK(run(s).lost == 0);
}

TEST_CASE("restitution_0_05_runs_stable_at_its_own_bound_and_restitutes_5_percent") {
  const Scenario s = hard("restitution_005");
  CHECK(rate(run(s)) > 0);
  // A head-on pair at this dt: the restitution that comes out (first order in dt: absolute
  // error ~0.03 at 15 steps per contact, docs/USER_GUIDE.md, 'Time step').
  const double v = 0.5;
  auto b = native({{-0.51, 0, v, 0, 0, 0.5}, {0.51, 0, -v, 0, 0, 0.5}}, s.contact, 0, s.time.dt);
  b->advance(2000);
  const GrainState& st = b->state();
  const double e = (st.vx[index_of(st, 1)] - st.vx[index_of(st, 0)]) / (2 * v);
  MESSAGE("restitution out " << e);
  CHECK(e == doctest::Approx(0.05).epsilon(0.4));
}

TEST_CASE("friction_0_never_spins_a_grain_and_flows_faster_than_friction_10") {
  GrainState st;
  const MemberResult frictionless = run(hard("friction_0"), &st);
  for (double w : st.omega) REQUIRE(w == 0.0);
  const MemberResult sticky = run(hard("friction_10"));
  MESSAGE("discharge rate: friction 0: " << rate(frictionless) << ", friction 10: " << rate(sticky));
  CHECK(rate(frictionless) > 1.2 * rate(sticky));
}

TEST_CASE("stiffness_1e4_and_1e8_run_stable_at_the_accuracy_bound") {
  for (const char* name : {"stiffness_1e4", "stiffness_1e8"}) {
    CAPTURE(name);
    const Scenario s = hard(name);
    const double r_min = s.grains.diameter * (1 - s.grains.polydispersity) / 2;
    const TimeStepBounds tb = time_step_bounds(s.contact, s.walls, disc_mass(s.grains.density, r_min));
    CHECK(s.time.dt == doctest::Approx(tb.accuracy).epsilon(0.01));
    const MemberResult m = run(s);
    CHECK(m.lost == 0);
    CHECK(rate(m) > 0);
  }
}

TEST_CASE("monodisperse_discs_crystallise_and_a_wide_size_distribution_runs_stable" * doctest::test_suite("slow")) {
  const Scenario mono = hard("monodisperse");
  const Scenario poly = hard("monodisperse", {"grains.polydispersity=0.1"});
  SiloSetup a = make_silo(mono, "native", 1), b = make_silo(poly, "native", 1);
  a.backend->advance(40000), b.backend->advance(40000);
  const double order_mono = hexatic_order(a.backend->state(), 1), order_poly = hexatic_order(b.backend->state(), 1);
  MESSAGE("hexatic order after settling: monodisperse " << order_mono << ", polydispersity 0.1 " << order_poly);
  CHECK(order_mono > 0.8);
  CHECK(order_mono > order_poly + 0.1);
  CHECK(run(mono).lost == 0);
  CHECK(rate(run(hard("polydispersity_05"))) > 0);
}

TEST_CASE("outlets_at_the_wall_flow_and_lose_nothing") {
  for (const char* name : {"flush_right_wall", "widest_e13"}) {
    CAPTURE(name);
    const Scenario s = hard(name);
    CHECK(s.silo.outlet.gap_to_right_wall == 0);
    MemberRun r(s, "native", 0);
    REQUIRE(r.run(RunControl{}));
    CHECK(r.result().lost == 0);
    // Grains leave along the wall: the bin at the outlet's right corner (the foot of the wall) flows.
    EnsembleResult e;
    e.members.push_back(r.result());
    const auto rows = ensemble_profile(s, e);
    const auto corner = std::find_if(rows.begin(), rows.end(), [](const ProfileRow& p) { return std::fabs(p.xhat - 1) < 1e-9; });
    REQUIRE(corner != rows.end());
    CHECK(corner->vy < -0.2);
  }
}

TEST_CASE("an_overlapping_filling_relaxes_without_an_explosion") {
  const Scenario s = hard("overlapping_filling");
  // Without the speed cap the same filling explodes: springs compressed by up to 0.2 d release
  // k delta^2 / 2 ~ 2e4 per contact.
  {
    SiloSetup silo = make_silo(s, "native", member_seed(s.ensemble.seed, 0));
    silo.backend->advance(500);
    double vmax = 0;
    for (std::size_t i = 0; i < silo.backend->state().size(); ++i)
      vmax = std::max(vmax, std::hypot(silo.backend->state().vx[i], silo.backend->state().vy[i]));
    MESSAGE("without relaxation: fastest grain " << vmax);
    CHECK(vmax > 20);
  }
  // With it: the member relaxes, settles and flows, and the monitor never fires.
  MemberRun r(s, "native", 0);
  REQUIRE(r.phase() == MemberRun::Phase::Relaxing);
  REQUIRE(r.run(RunControl{}));
  MESSAGE("relaxed in " << static_cast<double>(r.result().relax_steps) * s.time.dt << " time units");
  CHECK(r.result().relax_steps > 0);
  CHECK(r.result().settled_kinetic_energy < s.filling.settled_kinetic_energy);
  CHECK(r.result().lost == 0);
  CHECK(rate(r.result()) > 0);
}

TEST_CASE("a_deep_static_pile_never_gains_energy_and_its_creep_dies_out" * doctest::test_suite("slow")) {
  // The paper's tangential force is a capped dashpot (no static friction), so a loaded pile
  // creeps by small slips; what must hold is that it only loses energy and that the creep slows
  // down. A slip may come in any quarter of one pile, so the creep is judged on the mean of 8
  // fillings: the second half of the time sinks less than 0.8 of the first, and the last quarter
  // less than 0.7 of the first. Measured on these 8 fillings in three realisations of
  // the round-off (this pair order, the order reversed, a skin of 0.1 d): the halves' ratio 0.43,
  // 0.42 and 0.60; the last quarter over the first 0.25, 0.32 and 0.49. Single piles sink 0.04 to
  // 0.28 d in all, and their quarters do not always fall (with 4 fillings, the mean's last quarter
  // rose in one of two orders).
  const Scenario s = hard("deep_static_pile");
  constexpr int kPiles = 8;
  std::vector<std::vector<double>> step(kPiles);
  std::vector<int> gained(kPiles, 0), lost(kPiles, 0);
  std::vector<std::thread> pool;
  for (int p = 0; p < kPiles; ++p)
    pool.emplace_back([&, p] {
      SiloSetup silo = make_silo(s, "native", static_cast<std::uint64_t>(p + 1));
      Backend& b = *silo.backend;
      b.advance(100000);  // 10 time units: settled
      const double y0 = centre_of_mass_y(b.state());
      double energy = mechanical_energy(b, s.gravity), sunk = 0;
      const double tolerance = 1e-6 * total_mass(b.state()) * s.gravity * s.grains.diameter;
      for (int k = 0; k < 4; ++k) {  // 4 x 2.5 time units
        for (int j = 0; j < 25; ++j) {
          b.advance(1000);
          const double e = mechanical_energy(b, s.gravity);
          if (e > energy + tolerance) ++gained[static_cast<std::size_t>(p)];
          energy = e;
        }
        const double now = y0 - centre_of_mass_y(b.state());
        step[static_cast<std::size_t>(p)].push_back(now - sunk);
        sunk = now;
      }
      lost[static_cast<std::size_t>(p)] = static_cast<int>(silo.events->lost);
    });
  for (auto& th : pool) th.join();
  std::vector<double> mean(4, 0.0);
  for (int p = 0; p < kPiles; ++p) {
    CHECK(gained[static_cast<std::size_t>(p)] == 0);
    CHECK(lost[static_cast<std::size_t>(p)] == 0);
    const std::vector<double>& sink = step[static_cast<std::size_t>(p)];
    for (std::size_t k = 0; k < 4; ++k) mean[k] += sink[k] / kPiles;
    CHECK(std::accumulate(sink.begin(), sink.end(), 0.0) < 0.5 * s.grains.diameter);  // < 0.6% of the column height
  }
  MESSAGE("mean sinking per quarter: " << mean[0] << ", " << mean[1] << ", " << mean[2] << ", " << mean[3]);
  CHECK(mean[2] + mean[3] < 0.8 * (mean[0] + mean[1]));
  CHECK(mean[3] < 0.7 * mean[0]);
}

TEST_CASE("the_fastest_grain_the_scene_allows_does_not_tunnel_through_the_base") {
  // Paper silo at full height: the loader's largest speed, a grain arriving at it on the base.
  const Scenario s = hard("fast_drop");
  const double v = s.largest_speed, r = 0.45, m = disc_mass(1, r);
  CHECK(v * s.time.dt < 0.1 * r);  // what the loader checked
  auto b = native({{0, r + 0.01, 0, -v, 0, r}}, s.walls, s.gravity, s.time.dt, silo_geometry(s).walls(true));
  double lowest = 1e9, vy_max = 0;
  for (int k = 0; k < 3000; ++k) {
    b->advance(1);
    lowest = std::min(lowest, b->state().y[0]);
    vy_max = std::max(vy_max, b->state().vy[0]);
  }
  const double predicted = v * std::sqrt(m / s.walls.stiffness);  // undamped peak overlap
  MESSAGE("speed " << v << ": peak overlap " << r - lowest << " (undamped bound " << predicted << "), rebound " << vy_max / v);
  CHECK(lowest > 0);                            // never through the base
  CHECK(r - lowest <= predicted);               // the damped peak is below the undamped one
  CHECK(r - lowest > 0.9 * predicted);          // ... but close to it: zeta = 0.034
  CHECK(vy_max / v == doctest::Approx(s.walls.restitution).epsilon(0.02));  // and it bounces back
}

TEST_CASE("an_outlet_of_three_grains_jams_and_the_run_says_so" * doctest::test_suite("slow")) {
  // Whether one member jams within its 30 time units is a matter of chance (of round-off, for a
  // given seed): judged on 8 members, at least 5 jam. Measured in three realisations
  // of the round-off: 7 of 8 with this pair order, 8 with it reversed, 7 with a skin of 0.1 d
  // (member 0 alone, which the test used to run, did not jam with that skin). Each jammed member
  // must have ended early and say when.
  const Scenario s = hard("jam_D3");
  constexpr int kMembers = 8;
  EnsembleResult e;
  e.members.resize(kMembers);
  std::vector<std::thread> pool;
  for (int k = 0; k < kMembers; ++k)
    pool.emplace_back([&, k] {
      MemberRun r(s, "native", k);
      r.run(RunControl{});
      e.members[static_cast<std::size_t>(k)] = r.result();
    });
  for (auto& th : pool) th.join();
  const auto summary = make_summary(s, "native", e, 1);
  int jammed = 0;
  for (int k = 0; k < kMembers; ++k) {
    const MemberResult& m = e.members[static_cast<std::size_t>(k)];
    CAPTURE(k);
    if (!m.jammed) continue;
    ++jammed;
    MESSAGE("member " << k << " jammed at " << m.jam_time << " after the outlet opened");
    CHECK(m.sampling_steps < std::lround(s.time.duration / s.time.dt));  // it ended early
    CHECK(summary["per_member"][static_cast<std::size_t>(k)]["jammed"] == true);
    CHECK(summary["per_member"][static_cast<std::size_t>(k)]["jam_time"].get<double>() == doctest::Approx(m.jam_time));
  }
  MESSAGE(jammed << " of " << kMembers << " members jammed");
  CHECK(jammed >= 5);
  CHECK(summary["jammed"] == true);
  // A flowing outlet is not jammed.
  EnsembleResult flowing;
  flowing.members.push_back(run(hard("flush_right_wall")));
  CHECK(make_summary(s, "native", flowing, 1)["jammed"] == false);
}

TEST_CASE("a_long_discharge_keeps_every_grain_and_a_steady_centre_of_mass" * doctest::test_suite("slow")) {
  const Scenario s = hard("long_discharge");
  SiloSetup silo = make_silo(s, "native", 4);
  Backend& b = *silo.backend;
  b.advance(40000);
  b.set_walls(silo.geometry.walls(false));
  b.advance(50000);  // transient
  const GrainState& st = b.state();
  const double mass0 = total_mass(st);
  std::vector<double> first, second, com_x;
  for (int k = 0; k < 60; ++k) {  // 30 time units
    b.advance(5000);
    std::vector<std::uint32_t> ids = st.id;
    std::sort(ids.begin(), ids.end());
    for (std::uint32_t i = 0; i < ids.size(); ++i) REQUIRE(ids[i] == i);
    CHECK(total_mass(st) == doctest::Approx(mass0).epsilon(1e-14));
    (k < 30 ? first : second).push_back(centre_of_mass_y(st));
    double mx = 0;
    for (std::size_t i = 0; i < st.size(); ++i) mx += st.mass[i] * st.x[i];
    com_x.push_back(mx / mass0);
  }
  auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); };
  double spread = 0;
  for (double y : first) spread = std::max(spread, std::fabs(y - mean(first)));
  MESSAGE("centre of mass height: first half " << mean(first) << ", second half " << mean(second) << " (fluctuation " << spread
                                               << "); mean x " << mean(com_x));
  CHECK(std::fabs(mean(second) - mean(first)) < 0.5);  // no drift beyond the flow's own fluctuation
  CHECK(std::fabs(mean(com_x)) < 0.5);                 // centric outlet: symmetric about x = 0
  CHECK(silo.events->lost == 0);
}

TEST_CASE("a_grain_exactly_on_an_outlet_corner_balances_and_tips_the_way_it_leans") {
  // The outlet's left corner is the end point of the left base segment; a disc centred exactly
  // above it is pushed straight up (closest point: the corner) and stays; nudged, it falls in or
  // rests on the base.
  const Scenario base = hard("grain_on_outlet_corner");
  const double corner = base.scene.walls[0].x1, y_eq = base.scene.grains[0].y;
  for (double nudge : {0.0, 0.05, -0.05}) {
    CAPTURE(nudge);
    Scenario s = base;
    s.scene.grains[0].x += nudge;
    const GrainState st = run_explicit_scene(s, "native", {}).final_state;  // 6 time units
    if (nudge == 0) {
      CHECK(st.x[0] == corner);  // no sideways force at all
      CHECK(st.y[0] == doctest::Approx(y_eq).epsilon(1e-6));
    } else if (nudge > 0) {
      CHECK(st.y[0] < 0);  // over the outlet: tipped off and fell
    } else {
      CHECK(st.y[0] == doctest::Approx(y_eq).epsilon(1e-4));  // on the base
      CHECK(st.x[0] < corner);
    }
  }
}

TEST_CASE("grains_at_the_foot_of_a_side_wall_stay_in_the_corner") {
  const Scenario base = hard("grains_at_wall_foot");
  const double left = base.scene.walls[2].x0, right = base.scene.walls[3].x0;
  {  // At rest in the corner, touching both walls: the base carries the weight, the wall nothing.
    Scenario s = base;
    s.scene.grains = {base.scene.grains[0]};
    const SceneResult r = run_explicit_scene(s, "native", {});
    CHECK(r.final_state.x[0] - left == doctest::Approx(0.5).epsilon(1e-9));
    CHECK(r.final_state.y[0] == doctest::Approx(base.scene.grains[0].y).epsilon(1e-9));
    CHECK(r.energy_final == doctest::Approx(r.energy_initial).epsilon(1e-9));  // nothing moves
  }
  {  // Thrown diagonally into the other corner at the paper silo's top speed: it never gets out.
    // Stepped one at a time here, to check every step.
    const SceneGrain& g = base.scene.grains[1];
    std::vector<WallSegment> walls;
    for (const auto& w : base.scene.walls) walls.push_back({{w.x0, w.y0}, {w.x1, w.y1}});
    auto b = native({{g.x, g.y, g.vx, g.vy, 0, g.diameter / 2}}, base.contact, base.gravity, base.time.dt, walls);
    double deepest = 0;
    for (int k = 0; k < 30000; ++k) {
      b->advance(1);
      const GrainState& st = b->state();
      REQUIRE(st.x[0] < right);
      REQUIRE(st.x[0] > left);
      REQUIRE((st.y[0] > 0 || std::fabs(st.x[0]) < 3));  // below the base only through the outlet
      if (std::fabs(st.x[0]) >= 3) deepest = std::max({deepest, 0.5 - (right - st.x[0]), 0.5 - (st.x[0] - left), 0.5 - st.y[0]});
    }
    MESSAGE("deepest overlap in the corner: " << deepest);
    CHECK(deepest < 0.25 * 0.5);
  }
}

TEST_CASE("a_size_ratio_of_4_runs_stable_and_the_smallest_grains_stay_inside" * doctest::test_suite("slow")) {
  for (const std::string backend : {"native", "box2d", "box2d_rigid"}) {
  CAPTURE(backend);
  const Scenario s = hard_on("size_ratio_4", backend);
  GrainState st;
  const MemberResult m = run(s, &st, backend);
  double smallest = 1e9, largest = 0;
  for (double r : st.radius) smallest = std::min(smallest, r), largest = std::max(largest, r);
  MESSAGE("radii " << smallest << " to " << largest << ", discharge rate " << rate(m));
  CHECK(largest / smallest > 3);
  CHECK(m.lost == 0);  // the lightest grains neither tunnel through a wall nor leave the silo
  CHECK(rate(m) > 0);
  const double half = s.silo.width / 2;
  int outside = 0;
  for (std::size_t i = 0; i < st.size(); ++i)
    outside += std::fabs(st.x[i]) > half - 0.9 * st.radius[i] || st.y[i] < -s.reinsertion.below;
  CHECK(outside == 0);
  }
}

TEST_CASE("restitution_0_01_runs_stable_and_its_restitution_converges_with_dt") {
  const Scenario s = hard("restitution_001");
  CHECK(rate(run(s)) > 0);
  // A head-on pair: the restitution that comes out tends to 0.01 as the contact is resolved
  // better (first order in dt), and is within 0.01 of it at a quarter of the scenario's dt.
  auto restitution_at = [&](double dt) {
    const double v = 0.5;
    auto b = native({{-0.51, 0, v, 0, 0, 0.5}, {0.51, 0, -v, 0, 0, 0.5}}, s.contact, 0, dt);
    b->advance(std::lround(0.2 / dt));
    const GrainState& g = b->state();
    return (g.vx[index_of(g, 1)] - g.vx[index_of(g, 0)]) / (2 * v);
  };
  const double e1 = restitution_at(s.time.dt), e4 = restitution_at(s.time.dt / 4), e16 = restitution_at(s.time.dt / 16);
  MESSAGE("restitution out at dt, dt/4, dt/16: " << e1 << ", " << e4 << ", " << e16);
  CHECK(std::fabs(e16 - 0.01) < std::fabs(e4 - 0.01));
  CHECK(std::fabs(e4 - 0.01) < std::fabs(e1 - 0.01));
  CHECK(std::fabs(e4 - 0.01) < 0.01);
  CHECK(e1 >= 0);  // never a pair that sticks or passes through
}

TEST_CASE("at_0_9_of_the_stability_bound_a_packing_stays_at_rest_and_a_long_discharge_stays_bounded") {
  const Scenario s = hard("near_stability_bound");
  const double bound = time_step_bounds(s.contact, s.walls, disc_mass(s.grains.density, s.smallest_radius)).stability;
  CAPTURE(bound);
  CHECK(s.time.dt == doctest::Approx(0.9 * bound).epsilon(0.02));
  // The packing, outlet closed, for 20 time units after it settled: damped, so its mechanical
  // energy must only fall; an integrator past its bound would feed it.
  SiloSetup silo = make_silo(s, "native", member_seed(s.ensemble.seed, 0));
  Backend& b = *silo.backend;
  b.advance(std::lround(s.filling.max_settle_time / s.time.dt));
  const double tolerance = 1e-6 * total_mass(b.state()) * s.gravity * s.grains.diameter;
  double energy = mechanical_energy(b, s.gravity), rise = 0;
  const double e0 = energy;
  for (int k = 0; k < 40; ++k) {
    b.advance(std::lround(0.5 / s.time.dt));
    const double e = mechanical_energy(b, s.gravity);
    rise = std::max(rise, e - energy);
    energy = e;
  }
  MESSAGE("mechanical energy over 20 time units: " << e0 << " -> " << energy << ", largest rise " << rise
                                                   << " (tolerance " << tolerance << ")");
  CHECK(rise <= tolerance);
  CHECK(energy <= e0);
  // The discharge: 25 time units at that dt, the monitor on, nothing lost, a steady flow; the
  // same on box2d, whose step is the same.
  for (const std::string backend : {"native", "box2d"}) {
    CAPTURE(backend);
    const MemberResult m = run(s, nullptr, backend);
    CHECK(m.lost == 0);
    CHECK(rate(m) > 0);
  }
}

TEST_CASE("an_outlet_0_9_of_the_silo_wide_recycles_every_grain_and_loses_none" * doctest::test_suite("slow")) {
  for (const std::string backend : {"native", "box2d", "box2d_rigid"}) {
  CAPTURE(backend);
  const Scenario s = hard_on("outlet_nearly_as_wide", backend);
  GrainState st;
  const MemberResult m = run(s, &st, backend);
  MESSAGE("reinserted " << m.reinserted << " of " << s.grains.count << " grains, discharge rate " << rate(m));
  CHECK(m.reinserted > 2 * s.grains.count);  // each grain goes round more than twice
  CHECK(m.lost == 0);
  CHECK(st.size() == static_cast<std::size_t>(s.grains.count));
  // Reinserted with its velocity (the paper's rule), a grain that falls through without meeting
  // the pile gains a free fall each round: speeds beyond the filled silo's largest. What must
  // hold is that no step moves a grain far enough to pass through another.
  double vmax = 0, rmin = 1e9;
  for (std::size_t i = 0; i < st.size(); ++i) vmax = std::max(vmax, std::hypot(st.vx[i], st.vy[i])), rmin = std::min(rmin, st.radius[i]);
  MESSAGE("fastest grain " << vmax << " (the filled silo's largest " << s.largest_speed << "): " << vmax * s.time.dt / rmin
                           << " smallest radii per step");
  CHECK(vmax * s.time.dt < 0.1 * rmin);
  }
}

TEST_CASE("a_fast_grain_into_a_packed_bed_stops_in_it_without_tunnelling") {
  for (const std::string backend : {"native", "box2d"}) {
  CAPTURE(backend);
  const Scenario s = hard("fast_grain_into_bed");
  SiloSetup silo = make_silo(s, backend, member_seed(s.ensemble.seed, 0));
  Backend& b = *silo.backend;
  b.advance(std::lround(s.filling.max_settle_time / s.time.dt));
  GrainState& st = b.state();
  // The top grain, lifted one diameter above the bed and thrown down at the paper silo's largest speed.
  std::size_t top = 0;
  for (std::size_t i = 0; i < st.size(); ++i)
    if (st.y[i] > st.y[top]) top = i;
  const double v = hard("fast_drop").largest_speed, r = st.radius[top];
  st.y[top] += 2 * r, st.vx[top] = 0, st.vy[top] = -v, st.omega[top] = 0;
  b.state_changed();
  (void)b.take_largest_overlap();
  double deepest = 0, lowest = 1e9;
  for (int k = 0; k < 400; ++k) {
    b.advance(10);
    deepest = std::max(deepest, b.take_largest_overlap().overlap);
    for (std::size_t i = 0; i < st.size(); ++i) lowest = std::min(lowest, st.y[i] - st.radius[i]);
  }
  // Against a bed the impact spreads over several contacts: the overlap stays below that of a
  // head-on hit on the base at that speed (the undamped bound v sqrt(m / k)).
  const double head_on = v * std::sqrt(disc_mass(1, r) / s.walls.stiffness);
  MESSAGE("speed " << v << " into the bed: deepest overlap " << deepest << " (head-on bound " << head_on << ")");
  CHECK(deepest < head_on);
  CHECK(lowest > -0.05);  // no grain pushed through the base
  int outside = 0;
  for (std::size_t i = 0; i < st.size(); ++i) outside += std::fabs(st.x[i]) >= s.silo.width / 2;
  CHECK(outside == 0);
  // It has given the bed nearly all its energy, and stayed above the base.
  CHECK(std::hypot(st.vx[top], st.vy[top]) < std::sqrt(0.05) * v);
  CHECK(st.y[top] > st.radius[top] - 0.05);
  }
}

TEST_SUITE_END();

// The laws beyond the paper's at their hard cases, on both soft-contact backends: each runs to
// its end under the stability monitor (an instability throws), loses no grain, and does what its
// physics says.
TEST_CASE("hertz_at_a_size_ratio_of_4_runs_stable_and_the_smallest_grains_stay_inside") {
  for (const std::string backend : {"native", "box2d"}) {
    CAPTURE(backend);
    const Scenario s = hard("hertz_size_ratio_4");
    REQUIRE(s.effects.hertz);
    GrainState st;
    const MemberResult m = run(s, &st, backend);
    double smallest = 1e9, largest = 0;
    for (double r : st.radius) smallest = std::min(smallest, r), largest = std::max(largest, r);
    MESSAGE(backend << ": radii " << smallest << " to " << largest << ", discharge rate " << rate(m));
    CHECK(largest / smallest > 3);
    CHECK(m.lost == 0);
    CHECK(rate(m) > 0);
    int outside = 0;
    for (std::size_t i = 0; i < st.size(); ++i) outside += std::fabs(st.x[i]) > s.silo.width / 2 - 0.9 * st.radius[i];
    CHECK(outside == 0);
  }
}

TEST_CASE("a_tangential_spring_as_stiff_as_the_normal_one_sets_the_bound_and_runs_stable_below_it") {
  const Scenario s = hard("tangential_spring_kt_kn");
  CHECK(s.step_bounds.stability_limited_by.find("tangential spring") != std::string::npos);
  CHECK(s.time.dt > 0.8 * s.step_bounds.stability);
  for (const std::string backend : {"native", "box2d"}) {
    CAPTURE(backend);
    const MemberResult m = run(s, nullptr, backend);
    CHECK(m.lost == 0);
    CHECK(rate(m) > 0);
  }
  // At the bound the loader refuses, naming the spring.
  try {
    hard("tangential_spring_kt_kn", {"time.dt=" + std::to_string(1.01 * s.step_bounds.stability)});
    FAIL("dt above the tangential spring's bound was accepted");
  } catch (const ScenarioError& e) {
    CHECK(std::string(e.what()).find("tangential spring") != std::string::npos);
  }
}

TEST_CASE("rolling_resistance_on_nearly_inelastic_grains_runs_stable" * doctest::test_suite("slow")) {
  const Scenario s = hard("rolling_restitution_002");
  REQUIRE(s.effects.rolling_resistance);
  for (const std::string backend : {"native", "box2d"}) {
    CAPTURE(backend);
    GrainState st;
    const MemberResult m = run(s, &st, backend);
    CHECK(m.lost == 0);
    CHECK(rate(m) > 0);
    double fastest_spin = 0;
    for (double w : st.omega) fastest_spin = std::max(fastest_spin, std::fabs(w));
    MESSAGE(backend << ": fastest spin " << fastest_spin << " at the end");
    CHECK(fastest_spin < 50);  // no spin runs away: free fall from the top gives |v| / r of about 20
  }
}

TEST_CASE("strong_cohesion_arches_over_the_outlet_and_the_run_says_so" * doctest::test_suite("slow")) {
  const Scenario s = hard("cohesion_arch");
  REQUIRE(s.effects.adhesion);
  for (const std::string backend : {"native", "box2d"}) {
    CAPTURE(backend);
    GrainState st;
    const MemberResult m = run(s, &st, backend);
    CHECK(m.jammed);
    CHECK(m.total().discharged == 0);
    CHECK(m.lost == 0);
    int below = 0;
    for (double y : st.y) below += y < 0;
    CHECK(below == 0);  // the arch holds every grain above the outlet
  }
  // Without the pull the same silo flows.
  const MemberResult free = run(hard("cohesion_arch", {"contact.normal=hertz", "contact.surface_energy=0", "time.duration=3"}));
  CHECK_FALSE(free.jammed);
  CHECK(rate(free) > 0);
}
