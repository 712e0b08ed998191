#pragma once
// One run of the silo protocol (a "member", the paper's data set) and an ensemble of them.
//
// Protocol per member: fill (seeded), settle with the outlet closed until the mean kinetic
// energy per grain drops below filling.settled_kinetic_energy (or filling.max_settle_time),
// open the outlet, run time.transient, then sample every time.sample_every steps for
// time.duration. Members run in parallel, one per thread; each is deterministic in its own
// seed, so results do not depend on the thread count.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "src/backend.h"
#include "src/outlet_profile.h"
#include "src/scenario.h"
#include "src/scene_events.h"

namespace silo {

inline constexpr int kTimeBlocks = 10;  // blocks of the sampling window, for one-member errors

struct MemberResult {
  int member = 0;
  std::uint64_t seed = 0;
  long settle_steps = 0, transient_steps = 0, sampling_steps = 0;
  double settled_kinetic_energy = 0;  // mean per grain when the outlet opened
  long reinserted = 0;                // during transient and sampling
  long lost = 0;                      // over the whole run, settling included
  double wall_seconds = 0;
  std::vector<ProfileSums> blocks;    // kTimeBlocks consecutive pieces of the sampling window

  long total_steps() const { return settle_steps + transient_steps + sampling_steps; }
  ProfileSums total() const;
};

struct Progress {
  std::atomic<long> particle_steps{0};
  std::atomic<int> members_done{0};
};

// A silo filled from `seed`, outlet closed, ready to advance: what every run starts from.
struct SiloSetup {
  SiloGeometry geometry;
  std::unique_ptr<SceneEvents> events;  // the backend holds a pointer to it
  std::unique_ptr<Backend> backend;
};
SiloSetup make_silo(const Scenario& s, const std::string& backend, std::uint64_t seed);

MemberResult run_member(const Scenario& s, const std::string& backend, int member, Progress* progress = nullptr);

struct EnsembleResult {
  std::vector<MemberResult> members;  // in member order
  double wall_seconds = 0;
};

// Runs ensemble.members members on `threads` threads; prints progress on stderr if `verbose`.
EnsembleResult run_ensemble(const Scenario& s, const std::string& backend, int threads, bool verbose);

}  // namespace silo
