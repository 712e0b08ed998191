#include "src/cli/sweep_commands.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "src/cli/common.h"
#include "src/cli/output_folder.h"
#include "src/core/console.h"
#include "src/sim/scenario.h"
#include "src/cluster/sweep_tasks.h"

namespace silo::cli {
namespace {

namespace fs = std::filesystem;

std::string out_dir(const Sweep& sw, const SweepCommandOptions& o) { return o.out.empty() ? "results/" + sw.name : o.out; }

Calibration speed_of(const Sweep& sw, const SweepCommandOptions& o) {
  if (o.speed < 0) throw ScenarioError("--speed must be > 0 particle-steps per second per core");
  if (o.speed > 0) return {o.speed, "given with --speed"};
  console::progress("calibrating the speed on %s (a silo of at most 5000 grains settled and flowing, ~15 s; --speed S skips it)\n", sw.configs.at(0).folder.c_str());
  return calibrate_speed(sw, 2.0);
}

// Every task with its cost and whether it is done; the total in core-hours at the measured speed.
int print_plan(const Sweep& sw, const std::string& out, const std::vector<SweepTask>& tasks, const Calibration& speed) {
  int settle = 0, finished = 0;
  double total = 0, left = 0;
  console::out("sweep %s: %zu configurations of %s, backend %s\n", sw.name.c_str(), sw.configs.size(), sw.base_file.c_str(),
              sw.backend.c_str());
  console::out("speed: %.3g particle-steps/s per core (%s)\n", speed.particle_steps_per_second, speed.how.c_str());
  int width = 22;  // the task column fits the longest name
  for (const SweepTask& t : tasks) width = std::max(width, static_cast<int>(t.describe(sw).size()));
  console::out("%6s  %-*s %14s %12s  %s\n", "index", width, "task", "particle-steps", "core-hours", "status");
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const SweepTask& t = tasks[i];
    const bool done = fs::exists(out) && task_finished(sw, out, t);
    const bool needed = !fs::exists(out) || (!done && task_needed(sw, out, t));
    settle += t.kind == SweepTask::Kind::Settle;
    finished += !needed;
    total += t.particle_steps;
    if (needed) left += t.particle_steps;
    const std::string checkpoint = done || !needed ? "" : task_checkpoint_status(sw, out, t);
    console::out("%6zu  %-*s %14.3g %12.3g  %s\n", i, width, t.describe(sw).c_str(), t.particle_steps,
                t.particle_steps / speed.particle_steps_per_second / 3600,
                done ? "done" : !needed ? "not needed (every member it settles for is done)"
                              : checkpoint.empty() ? "to do" : checkpoint.c_str());
  }
  for (const auto& c : sw.configs)
    if (c.same_as >= 0)
      console::out("%6s  %-*s same scenario as %s: run once, shown under both names\n", "-", width, c.folder.c_str(),
                  sw.configs[static_cast<std::size_t>(c.same_as)].folder.c_str());
  console::out("tasks: %zu (%d settle, %zu flow), %d done or not needed in %s\n", tasks.size(), settle, tasks.size() - settle,
              finished, out.c_str());
  console::out("cost left: at most %.3g particle-steps = %.3g core-hours at %.3g particle-steps/s per core "
              "(settling counted in full; it usually ends earlier); the whole sweep: %.3g core-hours\n",
              left, left / speed.particle_steps_per_second / 3600, speed.particle_steps_per_second,
              total / speed.particle_steps_per_second / 3600);
  return 0;
}

int print_reduction(const std::vector<ConfigReduction>& report, const std::string& out) {
  int missing = 0;
  for (const auto& r : report) {
    missing += static_cast<int>(r.missing.size());
    console::out("%-12s %d/%d members%s", r.folder.c_str(), r.members - static_cast<int>(r.missing.size()), r.members,
                r.written ? "" : " (nothing to reduce yet)");
    if (!r.missing.empty()) {
      console::out(", missing:");
      for (int k : r.missing) console::out(" %d", k);
    }
    console::out("\n");
  }
  if (missing > 0) {
    console::out("reduce: %d member(s) missing; the folders above hold what has finished (summary.json: members_missing)\n", missing);
    return 5;
  }
  console::out("reduce: complete\nnext: silo analyze %s\n", out.c_str());
  return 0;
}

}  // namespace

SweepCommands add_sweep_commands(CLI::App& app, SweepCommandOptions& o) {
  SweepCommands c{};
  c.sweep = app.add_subcommand("sweep", "run a base scenario over outlet widths x eccentricities (src/cluster/sweep.h) as "
                                        "independent tasks, locally or on a Slurm cluster; rerun to continue");
  c.sweep->add_option("sweep", o.file, "sweep JSON file, e.g. scenarios/paper/quick.sweep.json")->required();
  c.sweep->add_option("--out", o.out, "folder (default results/<sweep name>)");
  c.sweep->add_option("--threads", o.threads, "tasks in parallel (default: all cores)")->check(thread_count());
  c.sweep->add_flag("--plan", o.plan, "list the tasks, their cost in core-hours, what is done and how far checkpoints got; run nothing");
  c.sweep->add_option("--speed", o.speed, "particle-steps per second per core for the estimates (default: measured here)");
  c.sweep->add_flag("--slurm", o.slurm, "write Slurm job arrays over the unfinished tasks into OUT/slurm/");
  c.sweep->add_flag("--submit", o.submit, "with --slurm: submit them (OUT/slurm/submit.sh)");
  c.sweep->add_option("--partition", o.slurm_options.partition, "with --slurm: the partition (default: the site's)");
  c.sweep->add_option("--account", o.slurm_options.account, "with --slurm: the account to charge");
  c.sweep->add_option("--sbatch", o.slurm_options.extra, "with --slurm: a further #SBATCH option, e.g. --sbatch=--qos=long");
  c.sweep->add_option("--max-running", o.slurm_options.max_running, "with --slurm: array tasks running at once (default 100)");
  c.sweep->add_option("--requeues", o.slurm_options.max_requeues, "with --slurm: requeues per task after a crash or its "
                                                                  "time limit (default 3)");
  c.sweep->add_option("--safety", o.slurm_options.safety, "with --slurm: time limit = safety x the estimate + 5 min (default 2)");
  c.sweep->add_option("--checkpoint-minutes", o.checkpoint_minutes, "checkpoint cadence of a running task (default 10)");

  c.task = app.add_subcommand("task", "run one task of a sweep (see silo sweep --plan): what a Slurm array task runs");
  c.task->add_option("sweep", o.file, "sweep JSON file")->required();
  c.task->add_option("--index", o.index, "the task's index")->required();
  c.task->add_option("--out", o.out, "the sweep's folder (default results/<sweep name>)");
  c.task->add_option("--checkpoint-minutes", o.checkpoint_minutes, "checkpoint cadence (default 10; always on SIGTERM)");

  c.reduce = app.add_subcommand("reduce", "each configuration's profile.csv and summary.json from the sweep's finished "
                                          "tasks; lists what is missing (exit 5)");
  c.reduce->add_option("sweep", o.file, "sweep JSON file")->required();
  c.reduce->add_option("--out", o.out, "the sweep's folder (default results/<sweep name>)");
  return c;
}

int sweep_command(const SweepCommandOptions& o, const std::atomic<bool>& stop) {
  const Sweep sw = load_sweep(o.file);
  const std::string out = out_dir(sw, o);
  const std::vector<SweepTask> tasks = sweep_tasks(sw);
  if (o.submit && !o.slurm) throw ScenarioError("--submit goes with --slurm");
  if (o.plan) return print_plan(sw, out, tasks, speed_of(sw, o));
  require_output_folder(out);
  claim_sweep_folder(sw, out);

  if (o.slurm) {
    SlurmOptions so = o.slurm_options;
    so.silo = fs::read_symlink("/proc/self/exe").string();
    so.checkpoint_minutes = o.checkpoint_minutes;
    const Calibration speed = speed_of(sw, o);
    const SlurmPlan p = write_slurm_jobs(sw, out, tasks, speed, so);
    console::out("slurm: %d settle task(s) (time limit %s), %d flow task(s) (time limit %s), then reduce and analyze\n",
                p.settle_tasks, p.settle_tasks ? slurm_time(p.settle_limit_s).c_str() : "-", p.flow_tasks,
                p.flow_tasks ? slurm_time(p.flow_limit_s).c_str() : "-");
    console::out("speed: %.3g particle-steps/s per core (%s)\n", speed.particle_steps_per_second, speed.how.c_str());
    if (!o.submit) {
      console::out("submit with: %s\n", p.submit_script.c_str());
      return 0;
    }
    const int rc = std::system(("bash " + p.submit_script).c_str());
    if (rc != 0) {
      console::error("%s failed (is sbatch on the PATH?)\n", p.submit_script.c_str());
      return 1;
    }
    console::out("submitted: job ids in %s/slurm/jobs.txt, logs in %s/slurm/logs/\n", out.c_str(), out.c_str());
    return 0;
  }

  int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  TaskControl c;
  c.stop = &stop;
  c.checkpoint_minutes = o.checkpoint_minutes;
  c.on_task_done = o.on_task_done;
  console::progress("sweep %s: %zu tasks (%zu configurations) on %d thread(s) into %s\n", sw.name.c_str(),
                 tasks.size(), sw.configs.size(), threads, out.c_str());
  const LocalSweep local = run_sweep_locally(sw, out, threads, c, true);
  console::out("tasks: %d run, %d already done\n", local.ran, local.already_done);
  if (!local.complete) {
    console::progress("interrupted: running tasks are checkpointed; rerun the same command to continue\n");
    return 130;
  }
  const int rc = print_reduction(reduce_sweep(sw, out), out);
  console::out("sweep: %s/sweep.json (%zu configurations)\n", out.c_str(), sw.configs.size());
  return rc;
}

int task_command(const SweepCommandOptions& o, const std::atomic<bool>& stop) {
  const Sweep sw = load_sweep(o.file);
  const std::string out = out_dir(sw, o);
  const std::vector<SweepTask> tasks = sweep_tasks(sw);
  if (o.index < 0 || o.index >= static_cast<long>(tasks.size()))
    throw ScenarioError("--index " + std::to_string(o.index) + ": sweep " + sw.name + " has " +
                        std::to_string(tasks.size()) + " tasks, 0 to " + std::to_string(tasks.size() - 1) +
                        " (silo sweep --plan lists them)");
  require_output_folder(out);
  claim_sweep_folder(sw, out);
  const SweepTask& t = tasks[static_cast<std::size_t>(o.index)];
  TaskControl c;
  c.stop = &stop;
  c.checkpoint_minutes = o.checkpoint_minutes;
  const TaskOutcome r = run_sweep_task(sw, out, t, c);
  if (r == TaskOutcome::Stopped) {
    console::out("task %ld (%s): stopped, checkpointed; run it again to continue\n", o.index, t.describe(sw).c_str());
    return 130;
  }
  console::out("task %ld (%s): %s\n", o.index, t.describe(sw).c_str(),
              r == TaskOutcome::Done        ? "done"
              : r == TaskOutcome::Continued ? "done, continued from its checkpoint"
                                            : "was already done");
  return 0;
}

int reduce_command(const SweepCommandOptions& o) {
  const Sweep sw = load_sweep(o.file);
  const std::string out = out_dir(sw, o);
  if (!fs::exists(fs::path(out) / "sweep.json"))
    throw ScenarioError("--out " + out + ": no sweep.json there; no task of this sweep has run into it");
  claim_sweep_folder(sw, out);  // refuses another sweep's folder
  console::open_log(out + "/run.log");
  return print_reduction(reduce_sweep(sw, out), out);
}

}  // namespace silo::cli
