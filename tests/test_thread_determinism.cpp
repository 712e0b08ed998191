// One silo on any number of threads takes the same steps, bit for bit: every grain's position,
// velocity and spin, the forces, the elastic energy, the contact counts, the deepest overlap and
// the scene's counts are those of one thread, after settling and after discharge with
// reinsertion (the Verlet list rebuilt and the grains reordered many times). So is a run whose
// thread count changes on the way, and one saved on two threads and resumed on three. And a run
// that records its contacts (the pair-by-pair kernel) takes the steps of one that does not.
#include <algorithm>
#include <cstring>

#include <doctest/doctest.h>

#include "helpers.h"
#include "engine/step_vectors.h"
#include "native_backend/native_backend.h"
#include "src/core/checkpoint.h"
#include "src/sim/member_run.h"
#include "src/sim/scenario.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

// Large enough for several blocks of pairs per thread, and for grains whose pairs straddle the
// threads' shares; all effects on (polydisperse discs, friction, rotation). Softer grains and a
// longer step (the same steps per contact) and a shallow reinsertion depth, so that grains are
// reinserted within seconds of test time.
Scenario flowing_silo() {
  return parse_scenario("{}", "threads.json",
                        {"silo.width=30", "silo.outlet.width=8", "grains.count=3200", "reinsertion.below=1",
                         "contact.stiffness=1e5", "time.dt=3e-4"});
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

struct Outcome {
  GrainState grains;
  std::vector<double> fx, fy, torque;
  double elastic_energy = 0;
  long contacts = 0, wall_contacts = 0;
  OverlapRecord deepest;
  long reinserted = 0, discharged = 0;
  std::size_t listed_pairs = 0;
  long rebuilds = 0;  // of the Verlet list, by this backend (a resumed one counts from its load)
};

Outcome outcome_of(SiloSetup& silo) {
  auto& b = dynamic_cast<NativeBackend&>(*silo.backend);
  return {b.state(), b.force_x(), b.force_y(), b.torque(), b.elastic_energy(), b.contact_count(), b.wall_contact_count(),
          b.take_largest_overlap(), silo.events->reinserted, silo.events->discharged, b.pair_finder().pair_count(), b.neighbour_rebuilds()};
}

void check_same(const Outcome& a, const Outcome& b) {
  CHECK(same_bits(a.grains.x, b.grains.x));
  CHECK(same_bits(a.grains.y, b.grains.y));
  CHECK(same_bits(a.grains.vx, b.grains.vx));
  CHECK(same_bits(a.grains.vy, b.grains.vy));
  CHECK(same_bits(a.grains.omega, b.grains.omega));
  CHECK(a.grains.id == b.grains.id);
  CHECK(same_bits(a.fx, b.fx));
  CHECK(same_bits(a.fy, b.fy));
  CHECK(same_bits(a.torque, b.torque));
  CHECK(std::memcmp(&a.elastic_energy, &b.elastic_energy, sizeof(double)) == 0);
  CHECK(a.contacts == b.contacts);
  CHECK(a.wall_contacts == b.wall_contacts);
  CHECK(a.deepest.overlap == b.deepest.overlap);
  CHECK(a.deepest.grain == b.deepest.grain);
  CHECK(a.deepest.partner == b.deepest.partner);
  CHECK(a.reinserted == b.reinserted);
  CHECK(a.discharged == b.discharged);
}

constexpr long kSettle = 4000, kFlow = 8000;

using TwoSteps = NativeBackend::TwoSteps;

// Settles with the outlet closed, opens it, discharges; `threads` for each half of each phase.
// `two`: whether a sweep over the grains may take two steps (automatic: only in large silos).
Outcome run_on(const Scenario& s, std::initializer_list<int> threads, TwoSteps two = TwoSteps::automatic,
               long* two_step_sweeps = nullptr, long* declined = nullptr, double* drift_ratio = nullptr,
               long* late_grains = nullptr) {
  SiloSetup silo = make_silo(s, "native", 11);
  dynamic_cast<NativeBackend&>(*silo.backend).set_two_steps(two);
  auto it = threads.begin();
  silo.backend->set_threads(*it++);
  silo.backend->advance(kSettle / 2);
  silo.backend->set_threads(*it++);
  silo.backend->advance(kSettle / 2);
  silo.backend->set_walls(silo.geometry.walls(false));
  silo.backend->set_threads(*it++);
  silo.backend->advance(kFlow / 2);
  silo.backend->set_threads(*it++);
  silo.backend->advance(kFlow / 2);
  const auto& native = dynamic_cast<const NativeBackend&>(*silo.backend);
  if (two_step_sweeps) *two_step_sweeps = native.two_step_sweeps();
  if (declined) *declined = native.two_steps_declined();
  if (drift_ratio) *drift_ratio = native.two_step_drift_ratio();
  if (late_grains) *late_grains = native.two_step_late_grains();
  return outcome_of(silo);
}

}  // namespace

TEST_CASE("a_silo_on_any_number_of_threads_takes_the_same_steps_bit_for_bit" * doctest::test_suite("slow")) {
  const Scenario s = flowing_silo();
  const Outcome one = run_on(s, {1, 1, 1, 1});
  REQUIRE(one.reinserted > 20);  // the discharge and the reinsertion were exercised
  MESSAGE("listed pairs ", one.listed_pairs, ", contacts ", one.contacts);
  REQUIRE(one.listed_pairs > 8 * 1024);  // two blocks of pairs or more for each of up to 4 threads
  for (int t : {2, 3, 4}) {
    CAPTURE(t);
    check_same(one, run_on(s, {t, t, t, t}));
  }
  SUBCASE("the thread count changed on the way") { check_same(one, run_on(s, {2, 1, 3, 2})); }
}

TEST_CASE("a_silo_saved_on_two_threads_resumes_on_three_bit_for_bit") {
  const Scenario s = flowing_silo();
  const Outcome one = run_on(s, {1, 1, 1, 1});
  const std::string path = test::scratch_path("threads.ckpt");
  {
    SiloSetup silo = make_silo(s, "native", 11);
    silo.backend->set_threads(2);
    silo.backend->advance(kSettle);
    silo.backend->set_walls(silo.geometry.walls(false));
    silo.backend->advance(kFlow / 2 + 37);  // not at a reordering
    CheckpointWriter w;
    silo.backend->save(w);
    silo.events->save(w);
    w.write_file(path, "threads");
  }
  SiloSetup silo = make_silo(s, "native", 11);
  silo.backend->set_walls(silo.geometry.walls(false));
  CheckpointReader r(path, "threads");
  silo.backend->load(r);
  silo.events->load(r);
  silo.backend->set_threads(3);
  silo.backend->advance(kFlow / 2 - 37);
  check_same(one, outcome_of(silo));
}

// Recording the contacts (trajectories of explicit scenes) runs the pair-by-pair kernel, and
// production runs the batched one (engine/contact_batch.h): the same arithmetic, so a
// recorded run takes the same steps, bit for bit.
TEST_CASE("recording_the_contacts_changes_no_bit_of_the_run") {
  const Scenario s = flowing_silo();
  const Outcome plain = run_on(s, {1, 1, 1, 1});
  SiloSetup silo = make_silo(s, "native", 11);
  silo.backend->set_contact_recording(true);
  silo.backend->advance(kSettle);
  silo.backend->set_walls(silo.geometry.walls(false));
  silo.backend->advance(kFlow);
  REQUIRE(!silo.backend->recorded_contacts().empty());
  check_same(plain, outcome_of(silo));
}

// A sweep over the grains that takes two steps (engine/soft_sphere_backend_impl.h: a
// second wave of pairs behind the first) takes the steps of two sweeps, bit for bit. It takes
// two only where its first step is sure to end needing neither a new list nor the scene (a
// reinserted grain, a grain crossing the outlet): had that bound been wrong, the second wave would
// have run past such a step, and the run stops with an error (or its bits differ).
TEST_CASE("a_sweep_that_takes_two_steps_takes_the_steps_of_two_sweeps_bit_for_bit") {
  const Scenario s = flowing_silo();
  const Outcome one = run_on(s, {1, 1, 1, 1}, TwoSteps::never);
  long sweeps = 0, declined = 0, late = 0;
  double drift_ratio = 0;
  const Outcome two = run_on(s, {1, 1, 1, 1}, TwoSteps::always, &sweeps, &declined, &drift_ratio, &late);
  MESSAGE("two-step sweeps ", sweeps, ", kept to one step ", declined, ", list rebuilds ", one.rebuilds,
          ", reinserted ", one.reinserted, ", discharged ", one.discharged, ", drift against its bound ", drift_ratio,
          ", late grains in two-step sweeps ", late);
  REQUIRE(one.reinserted > 20);
  // Reinserted grains, out of the cell order until the next reordering, were in two-step sweeps:
  // the second wave waited for each to complete its first step where its last pair was done.
  CHECK(late > 100);
  CHECK(sweeps > (kSettle + kFlow) / 4);  // most steps were taken two at a time
  // Each rebuild and each grain the scene handled needed a sweep kept to one step before it.
  CHECK(declined >= one.rebuilds / 2);
  CHECK(declined >= 20);
  // The bound held (a falling grain speeds up: the last step's speed alone is no bound), and is
  // not so loose that it says nothing.
  CHECK(drift_ratio <= 1);
  CHECK(drift_ratio > 0.2);
  check_same(one, two);
  CHECK(two.rebuilds == one.rebuilds);
  SUBCASE("and so on two threads, which take one step a sweep") { check_same(two, run_on(s, {2, 2, 2, 2})); }
}

// A silo that drains (no reinsertion): the grains that leave are removed from the state, between
// the two steps of a sweep or at its end, and the sweep that takes two steps still takes the
// steps of two sweeps.
TEST_CASE("a_draining_silo_takes_the_same_steps_two_a_sweep_or_one") {
  const Scenario s = parse_scenario("{}", "drain.json",
                                    {"silo.width=30", "silo.outlet.width=8", "grains.count=3200", "effects.reinsertion=false", "reinsertion.below=1",
                                     "contact.stiffness=1e5", "time.dt=3e-4"});
  auto run = [&](TwoSteps two, long& removed, long& sweeps) {
    SiloSetup silo = make_silo(s, "native", 11);
    auto& native = dynamic_cast<NativeBackend&>(*silo.backend);
    native.set_two_steps(two);
    silo.backend->advance(kSettle);
    silo.backend->set_walls(silo.geometry.walls(false));
    silo.backend->advance(kFlow);
    removed = silo.events->removed, sweeps = native.two_step_sweeps();
    return outcome_of(silo);
  };
  long removed_one = 0, removed_two = 0, sweeps_one = 0, sweeps_two = 0;
  const Outcome one = run(TwoSteps::never, removed_one, sweeps_one);
  const Outcome two = run(TwoSteps::always, removed_two, sweeps_two);
  MESSAGE("removed ", removed_one, ", two-step sweeps ", sweeps_two);
  REQUIRE(removed_one > 20);  // the silo drained: grains were removed, many sweeps stopped after one
  CHECK(sweeps_one == 0);
  CHECK(sweeps_two > (kSettle + kFlow) / 4);
  CHECK(removed_two == removed_one);
  REQUIRE(two.grains.size() == one.grains.size());
  check_same(one, two);
}

// Where the grid's shorter side is longer than a strip (CellList::kStrip; 8 cells here, in a silo
// 25 cells tall and 170 wide), the cells are numbered in strips, and the fused step completes each
// grain while the pairs of its strip go on (engine/soft_sphere_backend_impl.h, find_runs):
// a grain completed before its last pair would change the run. So the fused step, on one and on
// two threads, and two steps a sweep take the steps of the separate passes (a recorded run), bit
// for bit.
TEST_CASE("a_silo_of_several_cell_strips_takes_the_same_steps_fused_or_not_on_any_thread_count" * doctest::test_suite("slow")) {
  const Scenario s = parse_scenario("{}", "strips.json",
                                    {"silo.width=200", "silo.outlet.width=8", "grains.count=5800", "reinsertion.below=1",
                                     "contact.stiffness=1e5", "time.dt=3e-4"});
  auto run = [&](int threads, bool record, TwoSteps two = TwoSteps::automatic) {
    SiloSetup silo = make_silo(s, "native", 11);
    auto& native = dynamic_cast<NativeBackend&>(*silo.backend);
    native.set_two_steps(two);
    native.set_cell_strip(8);
    silo.backend->set_threads(threads);
    silo.backend->set_contact_recording(record);
    silo.backend->advance(kSettle);
    silo.backend->set_walls(silo.geometry.walls(false));
    silo.backend->advance(kFlow);
    const CellList& cells = native.pair_finder().cells();
    CHECK(cells.transposed());
    CHECK(cells.strips() >= 2);
    return outcome_of(silo);
  };
  const Outcome separate = run(1, true);
  REQUIRE(separate.reinserted > 5);
  check_same(separate, run(1, false));
  check_same(separate, run(2, false));
  check_same(separate, run(1, false, TwoSteps::always));  // the pairs across the strips' edges
}

// The step's loops compiled for SSE2 and for AVX2 (engine/step_vectors.h: the contact
// law, the kicks and drift): the same silo, settling and discharging, takes the same steps with
// either.
// Without AVX2 the SSE2 step is checked on one and two threads, and the AVX2 run is skipped.
TEST_CASE("a_silo_takes_the_same_steps_on_sse2_or_avx2") {
  const Scenario s = flowing_silo();
  const StepVectors before = step_vectors();
  set_step_vectors(StepVectors::sse2);
  const Outcome sse2 = run_on(s, {1, 1, 1, 1});
  const Outcome sse2_threads = run_on(s, {2, 2, 2, 2});
  REQUIRE(sse2.reinserted > 20);
  check_same(sse2, sse2_threads);
  if (!cpu_has_avx2()) {
    MESSAGE("this CPU has no AVX2: the AVX2 run is skipped; SSE2 was checked on one and two threads");
  } else {
    set_step_vectors(StepVectors::avx2);
    const Outcome avx2 = run_on(s, {1, 1, 1, 1});
    check_same(sse2, avx2);
  }
  set_step_vectors(before);
}

TEST_SUITE_END();
