// Whole silo runs, small enough for the test suite: a pile at rest stays at rest, grains are
// conserved through reinsertion, and a run is a deterministic function of its seed.
#include <algorithm>
#include <cmath>
#include <numeric>

#include <doctest/doctest.h>

#include "src/core/backend.h"
#include "src/sim/ensemble.h"
#include "src/sim/filling.h"
#include "src/sim/results.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

// A 20-wide silo with 600 grains (fill height ~28), D = 6.
Scenario small_silo(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {"silo.width=20", "silo.outlet.width=6", "grains.count=600", "ensemble.members=1"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return parse_scenario("{}", "small.json", sets);
}

// Kinetic + gravitational (g = 1) + spring energy in a closed box of half width `half_width`.
double mechanical_energy(const GrainState& s, double stiffness, double half_width) {
  double e = kinetic_energy(s);
  for (std::size_t i = 0; i < s.size(); ++i) {
    e += s.mass[i] * s.y[i];
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const double d = s.radius[i] + s.radius[j] - std::hypot(s.x[j] - s.x[i], s.y[j] - s.y[i]);
      if (d > 0) e += 0.5 * stiffness * d * d;
    }
    for (double d : {s.radius[i] - s.y[i], s.radius[i] - (s.x[i] + half_width), s.radius[i] - (half_width - s.x[i])})
      if (d > 0) e += 0.5 * stiffness * d * d;
  }
  return e;
}

EnsembleOptions threads(int n) {
  EnsembleOptions o;
  o.threads = n;
  return o;
}

}  // namespace

// The paper's tangential force is a capped dashpot with no spring: at zero slip it vanishes, so
// the model has no static friction and a pile under shear stress can only come to rest where
// normal forces alone balance it. A settled pile therefore keeps compacting, very slowly, by
// slips. What must hold: the mechanical energy (kinetic + gravitational + springs) never
// increases, the grains stay nearly at rest, and the column sinks by a small fraction of a
// diameter. The bounds come from 16 realisations (seeds 5 to 12, each also with the
// pair order reversed): the largest kinetic energy per grain 1.1e-5 to 2.8e-4 (speeds of 3% of
// sqrt(g d) at most), the sinking 0.004 to 0.031 d in 5 time units. Bounds set on the one
// realisation of seed 5 (1e-4 and 0.02) failed for 6 and 3 of them. (With a skin of 0.1 d,
// seed 5 gives 2.0e-4 and 0.027.)
TEST_CASE("settled_pile_never_gains_energy_and_only_compacts_slowly") {
  const Scenario s = small_silo();
  SiloSetup silo = make_silo(s, "native", 5);
  Backend* b = silo.backend.get();
  const SceneEvents& events = *silo.events;
  b->advance(150000);  // 15 time units: the pile settles
  const GrainState& st = b->state();
  auto centre_of_mass_height = [&] {
    double my = 0, m = 0;
    for (std::size_t i = 0; i < st.size(); ++i) my += st.mass[i] * st.y[i], m += st.mass[i];
    return my / m;
  };
  const double y0 = centre_of_mass_height();
  double energy = mechanical_energy(st, s.contact.stiffness, s.silo.width / 2);
  double ke_max = 0;
  for (int k = 0; k < 20; ++k) {  // 5 more time units
    b->advance(2500);
    const double e = mechanical_energy(st, s.contact.stiffness, s.silo.width / 2);
    CHECK(e <= energy + 1e-12 * std::fabs(energy));  // dissipative: never an energy gain
    energy = e;
    ke_max = std::max(ke_max, kinetic_energy(st) / static_cast<double>(st.size()));
  }
  const double sink = y0 - centre_of_mass_height();
  MESSAGE("after settling: largest kinetic energy per grain " << ke_max << ", centre of mass sank " << sink);
  CHECK(ke_max < 1e-3);   // speeds of 5% of sqrt(g d) at most (a flowing silo: ~0.5)
  CHECK(sink >= 0);       // compaction only: the pile never rises
  CHECK(sink < 0.06);     // < 6% of a diameter in 5 time units
  CHECK(events.lost == 0);
}

TEST_CASE("grains_are_conserved_through_reinsertion_and_never_leave_through_a_wall" * doctest::test_suite("slow")) {
  const Scenario s = small_silo();
  SiloSetup silo = make_silo(s, "native", 9);
  Backend* b = silo.backend.get();
  const SceneEvents& events = *silo.events;
  b->advance(50000);
  b->set_walls(silo.geometry.walls(false));
  const GrainState& st = b->state();
  std::vector<double> masses0 = st.mass;
  std::sort(masses0.begin(), masses0.end());
  for (int k = 0; k < 300; ++k) {  // 30 time units of discharge
    b->advance(1000);
    REQUIRE(st.size() == 600);
    std::vector<std::uint32_t> ids = st.id;
    std::sort(ids.begin(), ids.end());
    for (std::uint32_t i = 0; i < ids.size(); ++i) REQUIRE(ids[i] == i);  // same grains, none duplicated
    std::vector<double> masses = st.mass;
    std::sort(masses.begin(), masses.end());
    REQUIRE(masses == masses0);  // the same grains, bit for bit
    double worst_overlap = 0;  // reinsertion must not drop a grain into another
    for (std::size_t i = 0; i < st.size(); ++i) {
      REQUIRE(st.y[i] > -s.reinsertion.below - 1);
      if (st.y[i] > 0) REQUIRE(std::fabs(st.x[i]) < s.silo.width / 2);
      for (std::size_t j = i + 1; j < st.size(); ++j)
        worst_overlap = std::max(worst_overlap, st.radius[i] + st.radius[j] - std::hypot(st.x[j] - st.x[i], st.y[j] - st.y[i]));
    }
    // Impacts at the exit speed (~5 sqrt(g d)) overlap by v sqrt(m_e / k) ~ 3e-3 d.
    REQUIRE(worst_overlap < 0.02);
  }
  MESSAGE("reinserted " << events.reinserted << ", discharged " << events.discharged);
  CHECK(events.reinserted > 200);  // it really flowed
  CHECK(events.lost == 0);
  // In steady flow what leaves through the outlet comes back on top: the two counts agree up
  // to the grains in transit between y = 0 and y = -h_e.
  CHECK(std::abs(events.discharged - events.reinserted) < 40);
}

// With fewer members than threads the rest go inside the members: one member on two threads
// gives the one-thread profile and summary, byte for byte.
TEST_CASE("one_member_on_two_threads_gives_the_one_thread_results") {
  const Scenario s = small_silo({"grains.count=1500", "silo.width=20", "ensemble.members=1", "filling.max_settle_time=2",
                                 "time.transient=0.5", "time.duration=0.5"});
  REQUIRE(threads_per_member(2, 1) == 2);
  const EnsembleResult one = run_ensemble(s, "native", threads(1));
  const EnsembleResult two = run_ensemble(s, "native", threads(2));
  CHECK(profile_csv(ensemble_profile(s, one)) == profile_csv(ensemble_profile(s, two)));
  auto strip = [](nlohmann::json j) {  // timings and thread counts legitimately differ
    for (const char* k : {"wall_seconds", "particle_steps_per_second", "threads", "threads_per_member"}) j.erase(k);
    for (auto& m : j["per_member"]) m.erase("wall_seconds");
    return j;
  };
  CHECK(strip(make_summary(s, "native", one, 1)) == strip(make_summary(s, "native", two, 2)));
}

TEST_CASE("same_seed_gives_identical_results_for_any_thread_count") {
  const Scenario s = small_silo({"grains.count=300", "ensemble.members=3", "filling.max_settle_time=2",
                                 "time.transient=1", "time.duration=1"});
  const EnsembleResult one = run_ensemble(s, "native", threads(1));
  const EnsembleResult two = run_ensemble(s, "native", threads(2));
  const EnsembleResult again = run_ensemble(s, "native", threads(2));
  const std::string csv = profile_csv(ensemble_profile(s, one));
  CHECK(csv == profile_csv(ensemble_profile(s, two)));
  CHECK(csv == profile_csv(ensemble_profile(s, again)));
  auto strip = [](nlohmann::json j) {  // timings and thread counts legitimately differ
    for (const char* k : {"wall_seconds", "particle_steps_per_second", "threads", "threads_per_member"}) j.erase(k);
    for (auto& m : j["per_member"]) m.erase("wall_seconds");
    return j;
  };
  CHECK(strip(make_summary(s, "native", one, 1)) == strip(make_summary(s, "native", two, 2)));

  const Scenario other_seed = small_silo({"grains.count=300", "ensemble.members=3", "filling.max_settle_time=2",
                                          "time.transient=1", "time.duration=1", "ensemble.seed=2"});
  CHECK(csv != profile_csv(ensemble_profile(other_seed, run_ensemble(other_seed, "native", threads(2)))));
}

TEST_SUITE_END();
