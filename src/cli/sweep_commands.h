#pragma once
// The sweep commands of the silo CLI (src/cluster/sweep_tasks.h, src/cluster/slurm.h):
//   silo sweep SWEEP [--plan] [--slurm [--submit]]   all tasks locally, or list them, or as Slurm arrays
//   silo task SWEEP --index I                         one task (what a Slurm array task runs)
//   silo reduce SWEEP                                 per-configuration results from finished tasks
// Exit codes: 0 done; 2 bad input; 3 numerical failure; 5 reduce: tasks missing;
// 130 (SIGINT) / 143 (SIGTERM) stopped, with checkpoints.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "src/cluster/slurm.h"

namespace silo::cli {

struct SweepCommandOptions {
  std::string file, out;
  int threads = 0;
  bool plan = false, slurm = false, submit = false;
  double speed = 0;  // particle-steps per second per core for --plan/--slurm; 0: calibrate here
  double checkpoint_minutes = 10;
  long index = -1;   // silo task
  SlurmOptions slurm_options;
  std::function<void(int, int)> on_task_done;  // the Python module's progress (TaskControl)
};

// Registers sweep, task and reduce on `app`; the returned commands are checked with parsed().
struct SweepCommands {
  CLI::App *sweep, *task, *reduce;
};
SweepCommands add_sweep_commands(CLI::App& app, SweepCommandOptions& o);

// `stop` is set by SIGINT/SIGTERM; a stopped command returns 130.
int sweep_command(const SweepCommandOptions& o, const std::atomic<bool>& stop);
int task_command(const SweepCommandOptions& o, const std::atomic<bool>& stop);
int reduce_command(const SweepCommandOptions& o);

}  // namespace silo::cli
