#pragma once
// A sweep as a list of independent tasks: the unit a cluster schedules (silo task, silo sweep
// --slurm) and the local silo sweep runs on its cores.
//
//   index 0 .. M-1            settle tasks: member k's closed silo, settled once and shared by
//                             every configuration of the same filling (OUT/settled/)
//   index M .. M + C*M - 1    flow tasks: configuration c, member k, in configuration order; the
//                             outlet opens in the settled silo; writes OUT/<folder>/members/
//
// Each task is deterministic in its member's seed, idempotent (a finished task is recognised by
// its file's fingerprint and skipped), written atomically, and checkpoints (on SIGTERM too), so a
// preempted or requeued task continues where it stopped and ends as an uninterrupted one would.
// A flow task whose settled silo is missing settles it itself: running the settle tasks first is
// an economy, not a requirement. reduce_sweep turns whatever has finished into the results each
// configuration's folder holds for silo analyze, and says what is missing.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "src/cluster/sweep.h"

namespace silo {

struct SweepTask {
  enum class Kind { Settle, Flow };
  Kind kind = Kind::Flow;
  int config = 0;             // index in Sweep::configs (settle: the first configuration of its filling)
  int member = 0;
  double particle_steps = 0;  // at most: settling counted up to filling.max_settle_time
  std::string describe(const Sweep& sw) const;  // "settle member 3", "D10_e0 member 3"
};

std::vector<SweepTask> sweep_tasks(const Sweep& sw);

// OUT/sweep.json: written on first use; a folder that holds another sweep is refused
// (ScenarioError naming what differs). The same sweep with configurations added, or dropped
// before they wrote anything, is the same study: the record takes the new list.
void claim_sweep_folder(const Sweep& sw, const std::string& out);

struct TaskControl {
  double checkpoint_minutes = 10;               // wall-clock cadence of checkpoints (0: only on stop)
  const std::atomic<bool>* stop = nullptr;      // set: checkpoint and return Stopped
  std::atomic<long>* particle_steps = nullptr;  // progress counter
  // run_sweep_locally: after each task, (tasks finished, tasks), from the task's thread.
  std::function<void(int, int)> on_task_done;
};

enum class TaskOutcome {
  Done,
  Continued,    // done, continued from its checkpoint (a stopped, preempted or requeued task)
  AlreadyDone,  // its result was on disk
  Stopped       // checkpointed on control.stop
};

TaskOutcome run_sweep_task(const Sweep& sw, const std::string& out, const SweepTask& task, const TaskControl& control);

// Whether a task's result is on disk: its member file (of this scenario, backend and program),
// or its settled silo.
bool task_finished(const Sweep& sw, const std::string& out, const SweepTask& task);

// Whether a task still has something to do: a flow task not finished, or a settle task whose
// settled silo is missing while a flow task it serves (that member, that filling) is not done.
bool task_needed(const Sweep& sw, const std::string& out, const SweepTask& task);

// A flow task's checkpoint as a status line ("checkpointed at t = 812.4 after the outlet
// opened, 37 avalanches"); "" when it has none.
std::string task_checkpoint_status(const Sweep& sw, const std::string& out, const SweepTask& task);

struct LocalSweep {
  bool complete = false;   // false: stopped (control.stop) before every task finished
  int ran = 0;             // tasks computed (or continued from a checkpoint) by this call
  int already_done = 0;    // tasks whose result was on disk, or settle tasks no longer needed
};

// Every task on `threads` local threads, settle tasks first; stops (with checkpoints) when
// control.stop is set.
LocalSweep run_sweep_locally(const Sweep& sw, const std::string& out, int threads, const TaskControl& control, bool verbose);

struct ConfigReduction {
  std::string folder;
  int members = 0;           // the configuration's ensemble.members
  std::vector<int> missing;  // members not finished
  bool written = false;      // summary.json and profile.csv written (at least one member finished)
};

// Each configuration's run.json, profile.csv, field.csv and summary.json from the members that
// have finished (summary.json lists the missing ones); the same results an uninterrupted local
// run of the configuration writes, bit for bit in everything but the timings.
std::vector<ConfigReduction> reduce_sweep(const Sweep& sw, const std::string& out);

}  // namespace silo
