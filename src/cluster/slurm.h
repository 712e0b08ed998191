#pragma once
// A sweep on a cluster under Slurm (silo sweep SWEEP --slurm): job arrays over the sweep's tasks
// (src/cluster/sweep_tasks.h), written into OUT/slurm/ and submitted by OUT/slurm/submit.sh:
//   settle.sbatch   array over the settle tasks
//   flow.sbatch     array over the flow tasks, after the settle array (afterany: a flow task
//                   settles its member itself if its settle task failed)
//   reduce.sbatch   silo reduce, then silo analyze, after the flow array
// Only unfinished tasks are put in the arrays, so submitting again completes a sweep.
// Time limits come from a calibration: the speed measured on this machine (or given), times the
// task's particle-steps, times a safety factor. A task near its limit (SIGUSR1 from Slurm, 2
// minutes before) checkpoints and requeues itself; one that crashed or was killed is requeued
// too, up to max_requeues; bad input and numerical failures (exit 2, 3) are not, they would
// fail again. A cancelled task (scancel) stays cancelled until it is requeued by hand
// (scontrol requeue), and then continues from its checkpoint.
#include <string>
#include <vector>

#include "src/cluster/sweep.h"
#include "src/cluster/sweep_tasks.h"

namespace silo {

struct Calibration {
  double particle_steps_per_second = 0;  // per core
  std::string how;                       // what was measured, or "given"
  double contacts_per_grain = -1;        // of the silo timed (-1: given)
};

// Times member 0 of the first configuration, with at most 5000 grains, settled and flowing, on
// one thread, for about `seconds` (the settling before it takes some seconds more). Its contacts
// are those of a discharge, so its speed is near a flow task's: 4.6e7 for the paper sweep here,
// against 4.05e7 for the flowing paper silo by silo bench (the safety factor covers the rest).
Calibration calibrate_speed(const Sweep& sw, double seconds);

struct SlurmOptions {
  std::string silo;                 // absolute path of the silo executable the jobs run
  std::string partition, account;   // "" : the site's default
  std::vector<std::string> extra;   // further #SBATCH options, e.g. "--qos=long"
  int max_running = 100;            // array throttle (%N): tasks running at once
  int max_requeues = 3;             // per task, after a crash or its time limit
  double safety = 2;                // time limit = safety x the estimate + 5 minutes
  double checkpoint_minutes = 10;
};

struct SlurmPlan {
  std::string submit_script;               // OUT/slurm/submit.sh
  int settle_tasks = 0, flow_tasks = 0;    // unfinished, in the arrays
  long settle_limit_s = 0, flow_limit_s = 0;
};

// Writes OUT/slurm/*.sbatch and submit.sh (ScenarioError on bad options).
SlurmPlan write_slurm_jobs(const Sweep& sw, const std::string& out, const std::vector<SweepTask>& tasks,
                           const Calibration& speed, const SlurmOptions& options);

// "3,5-9,12": the indices as a Slurm array specification.
std::string array_spec(const std::vector<int>& indices);

// Slurm's time format, D-HH:MM:SS.
std::string slurm_time(long seconds);

}  // namespace silo
