// The bits of a short native run are a fixed function of the physics version: the final grains of
// one flowing member (settled, outlet open, reinsertion) hash to the golden value recorded for
// kPhysicsVersion, on one thread and on two. Member files and checkpoints are reused by that
// version (src/core/physics_version.h), so a change that moves any bit must bump it and record the new
// hash here; a refactor that keeps the bits passes unchanged and keeps every finished result.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "engine/step_vectors.h"
#include "src/core/checkpoint.h"
#include "src/sim/member_run.h"
#include "src/core/physics_version.h"
#include "src/sim/scenario.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

constexpr std::uint64_t kGoldenHash = 0xe0ff2a382edbc9f3;  // of kPhysicsVersion 1

// Softer grains and a longer step (the same steps per contact), so that it runs in seconds; large
// enough for the two threads to split the pairs.
Scenario golden_silo(const std::vector<std::string>& more = {}) {
  std::vector<std::string> sets = {"silo.width=30", "silo.outlet.width=8", "grains.count=3200", "reinsertion.below=1",
                                   "contact.stiffness=1e5", "time.dt=3e-4", "filling.max_settle_time=3", "time.transient=1",
                                   "time.duration=2", "ensemble.members=1", "ensemble.seed=7"};
  sets.insert(sets.end(), more.begin(), more.end());
  return parse_scenario("{}", "golden.json", sets);
}

template <class T>
void append(std::string& bytes, const std::vector<T>& v) {
  bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

std::uint64_t run_hash(int threads, const std::vector<std::string>& more = {}, const std::string& backend = "native") {
  const Scenario s = golden_silo(more);
  MemberRun run(s, backend, 0);
  RunControl c;
  c.checkpoint_minutes = 0;
  c.threads = threads;
  REQUIRE(run.run(c));
  const GrainState& g = run.backend().state();
  std::string bytes;
  append(bytes, g.x), append(bytes, g.y), append(bytes, g.vx), append(bytes, g.vy), append(bytes, g.omega), append(bytes, g.id);
  const MemberResult& r = run.result();
  const long counts[] = {r.settle_steps, r.reinserted, r.lost};
  bytes.append(reinterpret_cast<const char*>(counts), sizeof counts);
  const ProfileSums t = r.total();
  append(bytes, t.sum_vy), append(bytes, t.count), append(bytes, t.sum_phi);
  CHECK(r.reinserted > 0);  // the run reached reinsertion, where most of the bookkeeping is
  return fnv1a(bytes);
}

std::string hex(std::uint64_t h) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

TEST_CASE("a_short_native_run_has_the_golden_bits_of_its_physics_version_on_one_and_two_threads") {
  const std::uint64_t one = run_hash(1), two = run_hash(2);
  INFO("physics version ", kPhysicsVersion, ": golden ", hex(kGoldenHash), ", one thread ", hex(one), ", two threads ",
       hex(two), ". If the change is meant to move the bits, bump kPhysicsVersion (src/core/physics_version.h) and record the new "
       "hash here; otherwise it broke bit-identity.");
  CHECK(one == two);
  CHECK(one == kGoldenHash);
}

// The laws beyond the paper's run on their own force path (engine/material_forces.h), with the
// contacts' memory: their bits are fixed too, each composition's on one thread and on two. A
// shorter run of the same silo.
TEST_CASE("short_runs_of_the_other_contact_laws_have_their_golden_bits_on_one_and_two_threads" * doctest::test_suite("slow")) {
  const std::vector<std::string> shorter = {"filling.max_settle_time=2", "time.transient=0.5", "time.duration=1"};
  struct Law {
    std::vector<std::string> sets;
    std::uint64_t golden;
    std::string backend = "native";
  };
  const Law laws[] = {
      {{"contact.tangential=spring"}, 0x327b2c833e7ed34e},
      {{"contact.tangential=spring"}, 0xba67b3a0667a3990, "box2d"},  // Box2D's pairs: the memory realigned every step
      // Species: each pair's law looked up (the glass and rubber of scenarios/materials/binary_mixture.json).
      {{"contact.tangential=spring", R"(grains.species=[{"name": "glass", "fraction": 0.7},
          {"name": "rubber", "fraction": 0.3, "diameter": 1.5, "density": 0.5, "restitution": 0.5, "friction": 0.8}])"}, 0x16b7d6c46f93eb25},
      {{"contact.normal=hertz", "contact.stiffness=2e6", "contact.tangential=mindlin", "contact.tangential_stiffness=2e6",
        "contact.rolling=sds", "contact.rolling_stiffness=1e3", "contact.rolling_friction=0.1"}, 0x9b5da248a7ab1e1b},
      {{"contact.normal=dmt", "contact.stiffness=1e6", "contact.surface_energy=0.1", "contact.restitution=0.7"}, 0x0be67b503eda5b57},
  };
  for (const Law& law : laws) {
    std::vector<std::string> sets = shorter;
    sets.insert(sets.end(), law.sets.begin(), law.sets.end());
    // Box2D's pairs on one thread: the native cases check the team, and the first the batches'
    // law compiled for SSE2 as well as for the CPU's default (engine/material_batch.h).
    const bool native = law.backend == "native";
    const std::uint64_t one = run_hash(1, sets, law.backend), two = native ? run_hash(2, sets, law.backend) : one;
    const StepVectors vectors = step_vectors();
    set_step_vectors(StepVectors::sse2);
    const std::uint64_t sse2 = &law == laws ? run_hash(1, sets, law.backend) : one;
    set_step_vectors(vectors);
    INFO(law.backend, " ", law.sets.front(), std::string(law.sets.size() > 1 ? " ..." : ""), ": golden ", hex(law.golden),
         ", one thread ", hex(one), ", two threads ", hex(two), ", SSE2 ", hex(sse2),
         ". A change meant to move the bits bumps kPhysicsVersion and records the new hash.");
    CHECK(one == two);
    CHECK(one == sse2);
    CHECK(one == law.golden);
  }
}

// The eccentric study's shipped members (docs/reproduction/study) are reused only while their
// fingerprints are this build's: a new scenario key or a renamed one that enters the hash at its
// default would silently recompute 13 core-hours. Every shipped configuration is checked.
TEST_CASE("the_shipped_study_members_carry_this_builds_fingerprints") {
  namespace fs = std::filesystem;
  const fs::path study = fs::path(SILO_SOURCE_DIR) / "docs/reproduction/study";
  int checked = 0;
  for (const auto& dir : fs::directory_iterator(study)) {
    const fs::path run = dir.path() / "run.json", member = dir.path() / "members/member_0000.json";
    if (!fs::exists(run) || !fs::exists(member)) continue;
    std::ifstream r(run), m(member);
    const nlohmann::json rj = nlohmann::json::parse(r), mj = nlohmann::json::parse(m);
    const Scenario s = parse_scenario(rj.at("scenario_text").get<std::string>(), rj.at("scenario_file").get<std::string>(),
                                      rj.at("overrides").get<std::vector<std::string>>());
    CAPTURE(dir.path().filename().string());
    CHECK(member_fingerprint(s, rj.at("backend").get<std::string>(), 0) == mj.at("fingerprint").get<std::string>());
    ++checked;
  }
  CHECK(checked >= 10);
}

TEST_SUITE_END();
