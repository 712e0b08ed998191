// Nothing is lost: a member stopped at any chunk boundary and continued from its checkpoint ends
// with exactly the result of an uninterrupted run (bit for bit, through every phase), a damaged
// or foreign checkpoint is refused with a reason, and an ensemble rerun into the same folder
// reuses finished members and continues the rest.
#include <atomic>
#include <filesystem>
#include <fstream>

#include <doctest/doctest.h>

#include "src/sim/ensemble.h"
#include "src/sim/member_run.h"
#include "src/sim/results.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

Scenario small(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {"silo.width=12", "silo.outlet.width=5", "grains.count=200", "ensemble.members=3",
                                   "filling.max_settle_time=0.5", "time.transient=0.3", "time.duration=0.4",
                                   "time.sample_every=50"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return parse_scenario("{}", "small.json", sets);
}

nlohmann::json science(const MemberResult& m) {
  nlohmann::json j = to_json(m);
  j.erase("wall_seconds");
  return j;
}

// Runs member 0 to the end, restarting from its checkpoint (a new MemberRun, as a new process
// would) after every chunk; returns the number of restarts.
int run_with_restarts(const Scenario& s, const std::string& path, MemberResult& out, GrainState& final_state) {
  std::atomic<bool> stop{true};
  RunControl c;
  c.checkpoint_path = path;
  c.stop = &stop;
  int restarts = 0;
  for (;; ++restarts) {
    MemberRun run(s, "native", 0);
    if (restarts > 0) run.load_checkpoint(path);
    if (run.run(c)) {
      out = run.result();
      final_state = run.backend().state();
      return restarts;
    }
  }
}

void check_resume_is_exact(const Scenario& s) {
  MemberRun straight(s, "native", 0);
  REQUIRE(straight.run(RunControl{}));
  const std::string path = test::scratch_path("resume_exact.ckpt");
  MemberResult resumed;
  GrainState state;
  const int restarts = run_with_restarts(s, path, resumed, state);
  MESSAGE(restarts << " restarts");
  CHECK(restarts > 10);
  CHECK(science(resumed) == science(straight.result()));
  const GrainState& ref = straight.backend().state();
  CHECK(state.x == ref.x);  // bit for bit: vector<double> == compares every value exactly
  CHECK(state.y == ref.y);
  CHECK(state.vx == ref.vx);
  CHECK(state.omega == ref.omega);
  CHECK(state.id == ref.id);
  std::filesystem::remove(path);
}

}  // namespace

TEST_CASE("a_member_resumed_after_every_chunk_ends_bit_for_bit_as_an_uninterrupted_one") {
  check_resume_is_exact(small());
}

TEST_CASE("resume_is_exact_through_the_relaxation_of_an_overlapping_filling") {
  check_resume_is_exact(small({"filling.lattice_spacing=0.9", "filling.max_settle_time=2"}));
}

TEST_CASE("a_damaged_or_foreign_checkpoint_is_refused_with_the_reason") {
  const Scenario s = small();
  const std::string path = test::scratch_path("damaged.ckpt");
  {
    MemberRun run(s, "native", 0);
    std::atomic<bool> stop{true};
    RunControl c;
    c.checkpoint_path = path;
    c.stop = &stop;
    REQUIRE_FALSE(run.run(c));
  }
  MemberRun other_member(s, "native", 1);
  CHECK_THROWS_WITH(other_member.load_checkpoint(path), doctest::Contains("different scenario, backend or member"));
  const Scenario changed = small({"contact.friction=0.5"});
  MemberRun other_scenario(changed, "native", 0);
  CHECK_THROWS_WITH(other_scenario.load_checkpoint(path), doctest::Contains("different scenario"));

  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& b) { std::ofstream(path, std::ios::binary | std::ios::trunc) << b; };
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  write(flipped);
  MemberRun a(s, "native", 0);
  CHECK_THROWS_WITH(a.load_checkpoint(path), doctest::Contains("checksum mismatch (truncated or corrupted); deleting this file restarts"));
  write(bytes.substr(0, bytes.size() - 100));
  CHECK_THROWS_WITH(a.load_checkpoint(path), doctest::Contains("not a usable checkpoint"));
  write("not a checkpoint at all, but long enough to have a header........");
  CHECK_THROWS_WITH(a.load_checkpoint(path), doctest::Contains("wrong magic"));
  std::filesystem::remove(path);
}

TEST_CASE("an_ensemble_rerun_reuses_finished_members_and_gives_the_same_profile") {
  const Scenario s = small();
  const std::string dir = test::scratch_path("ensemble_rerun");
  std::filesystem::remove_all(dir);
  EnsembleOptions o;
  o.threads = 2;
  o.dir = dir;
  const EnsembleResult first = run_ensemble(s, "native", o);
  CHECK(first.reused == 0);
  for (int k = 0; k < 3; ++k) CHECK(std::filesystem::exists(member_file(dir, k)));
  std::filesystem::remove(member_file(dir, 1));  // as if member 1 had not finished
  const EnsembleResult second = run_ensemble(s, "native", o);
  CHECK(second.reused == 2);
  CHECK(profile_csv(ensemble_profile(s, first)) == profile_csv(ensemble_profile(s, second)));
  // A member file of another scenario is not mistaken for this one's.
  const Scenario other = small({"ensemble.seed=7"});
  CHECK(run_ensemble(other, "native", o).reused == 0);
  std::filesystem::remove_all(dir);
}

TEST_SUITE_END();
