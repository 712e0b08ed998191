#include "src/cluster/slurm.h"
#include "src/sim/backends.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <sys/stat.h>

#include "src/core/atomic_file.h"
#include "src/core/backend.h"
#include "src/sim/member_run.h"
#include "src/core/random.h"
#include "src/sim/scenario.h"
#include "version.h"

namespace silo {
namespace {

namespace fs = std::filesystem;

// A word for bash: single-quoted, with embedded single quotes closed and escaped.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string absolute(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

struct ArrayJob {
  std::string kind;  // "settle", "flow"
  std::vector<int> indices;
  double longest = 0;  // particle-steps of the longest task
  long limit_s = 0;
};

std::string task_script(const Sweep& sw, const std::string& out, const ArrayJob& job, const Calibration& speed,
                        const SlurmOptions& o) {
  const std::string logs = absolute(out) + "/slurm/logs";
  std::ostringstream b;
  b << "#!/bin/bash\n"
    << "#SBATCH --job-name=silo-" << sw.name << "-" << job.kind << "\n"
    << "#SBATCH --array=" << array_spec(job.indices) << "%" << o.max_running << "\n"
    << "#SBATCH --time=" << slurm_time(job.limit_s) << "\n"
    << "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --requeue\n#SBATCH --open-mode=append\n"
    << "#SBATCH --output=" << logs << "/" << job.kind << "_%a.log\n"
    << "#SBATCH --signal=B:USR1@120\n";
  if (!o.partition.empty()) b << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.account.empty()) b << "#SBATCH --account=" << o.account << "\n";
  for (const auto& x : o.extra) b << "#SBATCH " << x << "\n";
  char est[256];
  std::snprintf(est, sizeof est, "# The longest task: %.3g particle-steps, %.0f s at %.3g particle-steps/s (%s);\n"
                "# time limit = %g x that + 5 minutes.\n",
                job.longest, job.longest / speed.particle_steps_per_second, speed.particle_steps_per_second,
                speed.how.c_str(), o.safety);
  b << "# " << job.kind << " tasks of sweep " << sw.name << " (" << absolute(sw.file) << "), written by silo-dem "
    << kGitDescribe << "\n"
    << est
    << "silo=" << quoted(o.silo) << "\nsweep=" << quoted(absolute(sw.file)) << "\nout=" << quoted(absolute(out)) << "\n"
    << "max_requeues=" << o.max_requeues << "\n"
    << R"sh(task="${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
restarts=${SLURM_RESTART_COUNT:-0}
echo "silo-dem: task $SLURM_ARRAY_TASK_ID (job $task, restart $restarts) on $(hostname) at $(date -Is)"
# Slurm sends USR1 to this shell 2 minutes before the time limit: the task checkpoints and is requeued.
near_limit=0
trap 'near_limit=1; kill -TERM "$pid" 2> /dev/null' USR1
)sh"
    << "\"$silo\" task \"$sweep\" --out \"$out\" --index \"$SLURM_ARRAY_TASK_ID\" --checkpoint-minutes "
    << o.checkpoint_minutes << " &\n"
    << R"sh(pid=$!
wait "$pid"; rc=$?
while (( rc > 128 )) && kill -0 "$pid" 2> /dev/null; do wait "$pid"; rc=$?; done  # the trap interrupted wait
case $rc in
  0) exit 0 ;;
  2 | 3) echo "silo-dem: task $task failed (exit $rc: bad input or a numerical failure, see above); not requeued: it would fail again"
         exit "$rc" ;;
esac
if (( restarts < max_requeues )); then
  echo "silo-dem: task $task stopped (exit $rc$( ((near_limit)) && echo ', at its time limit')); requeued ($((restarts + 1)) of $max_requeues), it continues from its checkpoint"
  scontrol requeue "$task"
else
  echo "silo-dem: task $task stopped (exit $rc) and was requeued $max_requeues times already; giving up"
fi
exit "$rc"
)sh";
  return b.str();
}

std::string reduce_script(const Sweep& sw, const std::string& out, const SlurmOptions& o) {
  std::ostringstream b;
  b << "#!/bin/bash\n"
    << "#SBATCH --job-name=silo-" << sw.name << "-reduce\n"
    << "#SBATCH --time=01:00:00\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --output=" << absolute(out) << "/slurm/logs/reduce.log\n";
  if (!o.partition.empty()) b << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.account.empty()) b << "#SBATCH --account=" << o.account << "\n";
  b << "# The per-configuration results of sweep " << sw.name << " from its finished tasks, then the fits.\n"
    << "silo=" << quoted(o.silo) << "\nsweep=" << quoted(absolute(sw.file)) << "\nout=" << quoted(absolute(out)) << "\n"
    << R"sh("$silo" reduce "$sweep" --out "$out" || exit $?  # exit 5: tasks missing (listed above)
"$silo" analyze "$out"
)sh";
  return b.str();
}

void write_executable(const std::string& path, const std::string& text) {
  write_file_atomically(path, text);
  ::chmod(path.c_str(), 0755);
}

}  // namespace

std::string array_spec(const std::vector<int>& indices) {
  std::ostringstream s;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (i > 0) s << ',';
    s << indices[i];
    if (j > i) s << '-' << indices[j];
    i = j + 1;
  }
  return s.str();
}

std::string slurm_time(long seconds) {
  seconds = std::max(seconds, 60L);
  char t[32];
  std::snprintf(t, sizeof t, "%ld-%02ld:%02ld:%02ld", seconds / 86400, seconds / 3600 % 24, seconds / 60 % 60, seconds % 60);
  return t;
}

Calibration calibrate_speed(const Sweep& sw, double seconds) {
  const SweepConfig& c = sw.configs.at(0);
  // A flowing silo, not a fresh filling: a filling has almost no contacts and steps much faster,
  // which would make the time limits too short. The first configuration with at most 5000 grains,
  // settled and flowing for 2 time units, then timed.
  const Scenario full = parse_scenario(c.scenario_text, sw.base_file, c.sets, solver_of(sw.backend));
  std::vector<std::string> sets = c.sets;
  sets.push_back("grains.count=" + std::to_string(std::min(full.grains.count, 5000)));
  sets.push_back("time.transient=2");
  const Scenario s = parse_scenario(c.scenario_text, sw.base_file, sets, solver_of(sw.backend));
  MemberRun run(s, sw.backend, 0);
  RunControl control;
  control.until_flowing = true;
  run.run(control);  // jammed or drained: its grains are timed all the same
  Backend& b = run.backend();
  using clock = std::chrono::steady_clock;
  b.advance(20);  // warm the caches and the neighbour lists
  // The contacts of the state the timing starts from, which the run fixes: counted after the
  // timing they would depend on how many steps the budget allowed (the machine's load).
  const double grains = static_cast<double>(b.state().size());
  const double contacts_per_grain = grains > 0 ? static_cast<double>(b.contact_count()) / grains : 0;
  const auto t0 = clock::now();
  long steps = 0;
  double elapsed = 0, particle_steps = 0;
  while (elapsed < seconds) {
    particle_steps += 20 * static_cast<double>(b.state().size());  // a silo without reinsertion drains
    b.advance(20);
    steps += 20;
    elapsed = std::chrono::duration<double>(clock::now() - t0).count();
  }
  Calibration cal;
  cal.particle_steps_per_second = particle_steps / elapsed;
  cal.contacts_per_grain = contacts_per_grain;
  char how[200];
  std::snprintf(how, sizeof how, "measured here: %ld steps of %s member 0 flowing, %.0f grains, %.2f contacts per grain, backend %s",
                steps, c.folder.c_str(), grains, cal.contacts_per_grain, sw.backend.c_str());
  cal.how = how;
  return cal;
}

SlurmPlan write_slurm_jobs(const Sweep& sw, const std::string& out, const std::vector<SweepTask>& tasks,
                           const Calibration& speed, const SlurmOptions& o) {
  if (o.max_running < 1) throw ScenarioError("--max-running must be >= 1, got " + std::to_string(o.max_running));
  if (o.max_requeues < 0) throw ScenarioError("--requeues must be >= 0, got " + std::to_string(o.max_requeues));
  if (!(o.safety >= 1)) throw ScenarioError("--safety must be >= 1 (the time limit is safety x the estimate)");
  if (!(speed.particle_steps_per_second > 0)) throw ScenarioError("--speed must be > 0 particle-steps per second");
  ArrayJob settle{"settle", {}, 0, 0}, flow{"flow", {}, 0, 0};
  for (int i = 0; i < static_cast<int>(tasks.size()); ++i) {
    const SweepTask& t = tasks[static_cast<std::size_t>(i)];
    if (task_finished(sw, out, t)) continue;
    ArrayJob& job = t.kind == SweepTask::Kind::Settle ? settle : flow;
    job.indices.push_back(i);
    job.longest = std::max(job.longest, t.particle_steps);
  }
  const std::string dir = (fs::path(out) / "slurm").string();
  fs::create_directories(dir + "/logs");
  std::ostringstream submit;
  submit << "#!/bin/bash\n# Submits what is unfinished of sweep " << sw.name
         << ": the settle array, the flow array after it, the reduce job after that.\n"
         << "# Written by silo sweep --slurm; job ids go to jobs.txt beside it.\nset -euo pipefail\ncd \"$(dirname \"$0\")\"\n"
         << ": > jobs.txt\nafter=\"\"\n";
  for (ArrayJob* job : {&settle, &flow}) {
    if (job->indices.empty()) continue;
    job->limit_s = static_cast<long>(std::ceil(o.safety * job->longest / speed.particle_steps_per_second)) + 300;
    write_executable(dir + "/" + job->kind + ".sbatch", task_script(sw, out, *job, speed, o));
    submit << job->kind << "=$(sbatch --parsable $after " << job->kind << ".sbatch | cut -d';' -f1)\n"
           << "echo \"" << job->kind << " $" << job->kind << "\" | tee -a jobs.txt\n"
           << "after=\"--dependency=afterany:$" << job->kind << "\"\n";
  }
  write_executable(dir + "/reduce.sbatch", reduce_script(sw, out, o));
  submit << "reduce=$(sbatch --parsable $after reduce.sbatch | cut -d';' -f1)\necho \"reduce $reduce\" | tee -a jobs.txt\n";
  write_executable(dir + "/submit.sh", submit.str());
  return {dir + "/submit.sh", static_cast<int>(settle.indices.size()), static_cast<int>(flow.indices.size()),
          settle.limit_s, flow.limit_s};
}

}  // namespace silo
