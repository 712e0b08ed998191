#pragma once
// An ensemble of members (src/sim/member_run.h) run in parallel, one per thread; each member is
// deterministic in its own seed, so results do not depend on the thread count.
//
// With a results folder, each finished member is written at once (members/member_NNNN.json,
// atomically), running members checkpoint (checkpoints/member_NNNN.ckpt), and a rerun into the
// same folder reuses finished members and continues checkpointed ones: only what is missing is
// computed, and the result is the one an uninterrupted run gives.
#include <algorithm>
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "src/sim/member_run.h"
#include "src/sim/scenario.h"

namespace silo {

// Where a running ensemble stands, for a caller's progress display (the Python module's).
struct EnsembleProgress {
  int members_done = 0, members = 0;  // reused members count as done
  double simulated_time = 0;          // summed over the members computed here
  double elapsed_seconds = 0;
};

struct EnsembleOptions {
  int threads = 1;  // members run in parallel; threads left over go inside the members (fewer members than threads)
  bool verbose = false;            // progress on stderr
  std::string dir;                 // "" : nothing is written (tests)
  double checkpoint_minutes = 10;  // per running member, wall clock (0: off)
  long checkpoint_steps = 0;       // per running member, steps (0: off)
  const std::atomic<bool>* stop = nullptr;  // SIGINT/SIGTERM: checkpoint running members, start no more
  long dump_every = 0;             // member 0 writes VTK snapshots to DIR/dump every this many steps
  std::string settled_dir;         // "" : off; else members share their settled silo there (silo sweep)
  // Called about every 0.2 s from the thread that called run_ensemble, and once at the end.
  std::function<void(const EnsembleProgress&)> on_progress;
};

struct EnsembleResult {
  std::vector<MemberResult> members;  // finished members, in member order
  int reused = 0;                     // loaded from a previous run's member files
  int resumed = 0;                    // continued from a checkpoint
  bool interrupted = false;           // stopped: not every member finished
  double wall_seconds = 0;
};

EnsembleResult run_ensemble(const Scenario& s, const std::string& backend, const EnsembleOptions& options);

// How run_ensemble shares `threads` among `members`: members at once, and threads inside each.
inline int members_at_once(int threads, int members) { return std::max(1, std::min(threads, members)); }
inline int threads_per_member(int threads, int members) { return std::max(1, threads / members_at_once(threads, members)); }

// One member into a results folder, as run_ensemble runs it and as a sweep's task does: a
// checkpoint of it there is continued; the result is written atomically (members/member_NNNN.json,
// member 0 also writes snapshot.csv) and the checkpoint removed. `control` gives the cadence, the
// stop flag, the settled folder and the dump; the paths inside `dir` are set here.
// Returns no result when stopped (its checkpoint is written).
struct MemberOutcome {
  std::optional<MemberResult> result;
  bool resumed = false;  // continued from a checkpoint
};
MemberOutcome run_member_in_folder(const Scenario& s, const std::string& backend, const std::string& dir, int member,
                                   RunControl control);

// This member's result from a previous run into `dir`, if it is there and of exactly this
// scenario, backend and program; throws when the file is there but unreadable.
std::optional<MemberResult> finished_member(const std::string& dir, const Scenario& s, const std::string& backend, int member);

// Paths inside a results folder.
std::string member_file(const std::string& dir, int member);
std::string checkpoint_file(const std::string& dir, int member);
std::string failure_file(const std::string& dir, int member);

}  // namespace silo
