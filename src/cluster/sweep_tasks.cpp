#include "src/cluster/sweep_tasks.h"
#include "src/core/console.h"
#include "src/sim/backends.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "src/core/atomic_file.h"
#include "src/core/backend.h"
#include "src/sim/ensemble.h"
#include "src/sim/results.h"
#include "src/sim/run_record.h"
#include "src/sim/scenario.h"
#include "src/core/startup_cpus.h"

namespace silo {
namespace {

namespace fs = std::filesystem;

Scenario config_scenario(const Sweep& sw, int config) {
  const SweepConfig& c = sw.configs.at(static_cast<std::size_t>(config));
  return parse_scenario(c.scenario_text, sw.base_file, c.sets, solver_of(sw.backend));
}

std::string config_dir(const std::string& out, const SweepConfig& c) { return (fs::path(out) / c.folder).string(); }
std::string settled_dir(const std::string& out) { return (fs::path(out) / "settled").string(); }

// A configuration's run.json, as silo run writes it: silo run --resume continues the folder.
RunRecord run_record(const Sweep& sw, const SweepConfig& c) { return {sw.base_file, c.scenario_text, sw.backend, c.sets}; }

// The settle task's own checkpoint, beside the settled silo it is making.
std::string settling_checkpoint(const std::string& settled_path) {
  return settled_path.substr(0, settled_path.size() - std::string(".ckpt").size()) + ".settling.ckpt";
}

// A study grows or shrinks between sessions (a width added, one never started dropped): a
// configuration in both records must be the same, and one dropped must have left no folder.
// Returns what forbids the change, or "" when the new list may replace the old.
std::string configurations_conflict(const nlohmann::json& old, const nlohmann::json& mine, const std::string& out) {
  if (!old.is_array()) return "configurations differs";
  std::map<std::string, nlohmann::json> kept;
  for (const auto& c : mine) kept[c.value("folder", "")] = c;
  for (const auto& c : old) {
    const std::string folder = c.value("folder", "");
    const auto it = kept.find(folder);
    if (it == kept.end()) {
      if (fs::exists(fs::path(out) / folder))
        return "configuration " + folder + " is gone from the sweep file but its folder holds results";
    } else if (it->second != c) {
      return "configuration " + folder + " differs";
    }
  }
  return "";
}

// Whether the JSON file at `path` says `j` but for the commit of the program that wrote it: a
// reduction that finds nothing new then leaves a configuration's files (a committed study's) as
// they are.
bool same_but_commit(const std::string& path, const nlohmann::json& j) {
  std::ifstream in(path);
  if (!in) return false;
  nlohmann::json old = nlohmann::json::parse(in, nullptr, false);
  if (old.is_discarded() || !old.is_object()) return false;
  old["git"] = j.value("git", "");
  return old == j;
}

}  // namespace

std::string SweepTask::describe(const Sweep& sw) const {
  if (kind == Kind::Settle) return "settle member " + std::to_string(member);
  return sw.configs.at(static_cast<std::size_t>(config)).folder + " member " + std::to_string(member);
}

std::vector<SweepTask> sweep_tasks(const Sweep& sw) {
  std::vector<SweepTask> settle, flow;
  std::map<std::string, int> fillings;  // settled fingerprint of member 0 -> first configuration
  for (int c = 0; c < static_cast<int>(sw.configs.size()); ++c) {
    const Scenario s = config_scenario(sw, c);
    const double grains = s.grains.count;
    if (fillings.emplace(settled_fingerprint(s, sw.backend, 0), c).second)
      for (int k = 0; k < s.ensemble.members; ++k)
        settle.push_back({SweepTask::Kind::Settle, c, k, s.filling.max_settle_time / s.time.dt * grains});
    if (sw.configs[static_cast<std::size_t>(c)].same_as >= 0) continue;  // run once, under the first name
    for (int k = 0; k < s.ensemble.members; ++k)
      flow.push_back({SweepTask::Kind::Flow, c, k, (s.clogging.on() ? s.clogging.max_time : s.time.transient + s.time.duration) / s.time.dt * grains});
  }
  settle.insert(settle.end(), flow.begin(), flow.end());
  return settle;
}

void claim_sweep_folder(const Sweep& sw, const std::string& out) {
  const std::string record = (fs::path(out) / "sweep.json").string();
  const nlohmann::json mine = sw.to_json();
  if (fs::exists(record)) {
    std::ifstream in(record);
    const nlohmann::json old = nlohmann::json::parse(in, nullptr, false);
    // The base file by its text's hash: the same sweep may be named relative to another folder
    // (a Slurm job passes absolute paths) or run from another checkout (a study shipped in the
    // repository). Older records compare the canonical path, or the path as given.
    const char* base = old.is_discarded() ? "base" : old.contains("base_hash") ? "base_hash"
                                                   : old.contains("base_path") ? "base_path" : "base";
    for (const char* k : {base, "set", "backend"})
      if (old.is_discarded() || !old.contains(k) || old[k] != mine[k])
        throw ScenarioError("--out " + out + " holds another sweep (" + std::string(k) +
                            " differs); choose another folder or remove that one");
    const std::string conflict = configurations_conflict(old.value("configurations", nlohmann::json()), mine["configurations"], out);
    if (!conflict.empty())
      throw ScenarioError("--out " + out + " holds another sweep (" + conflict + "); choose another folder or remove that one");
    // Configurations added or dropped, or a record from before the pairs were listed: rewritten.
    if (old["configurations"] != mine["configurations"] ||
        old.value("same_scenario", nlohmann::json::object()) != mine["same_scenario"]) {
      nlohmann::json updated = old;
      updated["configurations"] = mine["configurations"];
      updated["same_scenario"] = mine["same_scenario"];
      write_file_atomically(record, updated.dump(2) + "\n");
    }
    return;
  }
  write_file_atomically(record, mine.dump(2) + "\n");
}

TaskOutcome run_sweep_task(const Sweep& sw, const std::string& out, const SweepTask& task, const TaskControl& control) {
  const Scenario s = config_scenario(sw, task.config);
  RunControl c;
  c.stop = control.stop;
  c.particle_steps = control.particle_steps;
  c.checkpoint_minutes = control.checkpoint_minutes;
  c.settled_dir = settled_dir(out);
  fs::create_directories(c.settled_dir);

  if (task.kind == SweepTask::Kind::Settle) {
    const std::string settled = settled_file(c.settled_dir, s, sw.backend, task.member);
    c.checkpoint_path = settling_checkpoint(settled);
    c.until_settled = true;
    MemberRun run(s, sw.backend, task.member);
    const bool resumed = fs::exists(c.checkpoint_path);
    if (resumed) run.load_checkpoint(c.checkpoint_path);
    if (!run.run(c)) return TaskOutcome::Stopped;
    fs::remove(c.checkpoint_path);
    if (run.result().settled_shared) return TaskOutcome::AlreadyDone;
    return resumed ? TaskOutcome::Continued : TaskOutcome::Done;
  }

  const SweepConfig& config = sw.configs.at(static_cast<std::size_t>(task.config));
  const std::string dir = config_dir(out, config);
  if (finished_member(dir, s, sw.backend, task.member)) return TaskOutcome::AlreadyDone;
  run_record(sw, config).write(dir);  // what the folder was made by (every task writes the same text)
  const MemberOutcome m = run_member_in_folder(s, sw.backend, dir, task.member, c);
  if (!m.result) return TaskOutcome::Stopped;
  return m.resumed ? TaskOutcome::Continued : TaskOutcome::Done;
}

bool task_finished(const Sweep& sw, const std::string& out, const SweepTask& task) {
  const Scenario s = config_scenario(sw, task.config);
  if (task.kind == SweepTask::Kind::Settle) return fs::exists(settled_file(settled_dir(out), s, sw.backend, task.member));
  return finished_member(config_dir(out, sw.configs.at(static_cast<std::size_t>(task.config))), s, sw.backend, task.member)
      .has_value();
}

bool task_needed(const Sweep& sw, const std::string& out, const SweepTask& task) {
  if (task_finished(sw, out, task)) return false;
  if (task.kind == SweepTask::Kind::Flow) return true;
  const std::string filling = settled_fingerprint(config_scenario(sw, task.config), sw.backend, task.member);
  for (const SweepTask& t : sweep_tasks(sw))
    if (t.kind == SweepTask::Kind::Flow && t.member == task.member &&
        settled_fingerprint(config_scenario(sw, t.config), sw.backend, t.member) == filling && !task_finished(sw, out, t))
      return true;
  return false;
}

std::string task_checkpoint_status(const Sweep& sw, const std::string& out, const SweepTask& task) {
  if (task.kind != SweepTask::Kind::Flow) return "";
  const std::string path = checkpoint_file(config_dir(out, sw.configs.at(static_cast<std::size_t>(task.config))), task.member);
  if (!fs::exists(path)) return "";
  const Scenario s = config_scenario(sw, task.config);
  try {
    const MemberResult m = checkpointed_result(s, sw.backend, task.member, path);
    const long flowing = m.transient_steps + m.sampling_steps;
    if (flowing == 0) return "checkpointed before the outlet opened";
    char text[160];
    std::snprintf(text, sizeof text, "checkpointed at t = %.1f after the outlet opened", static_cast<double>(flowing) * s.time.dt);
    std::string status = text;
    if (s.clogging.on()) status += ", " + std::to_string(m.avalanches.size()) + " avalanches";
    return status;
  } catch (const std::exception& e) {
    return std::string("its checkpoint is not usable: ") + e.what();
  }
}

LocalSweep run_sweep_locally(const Sweep& sw, const std::string& out, int threads, const TaskControl& control, bool verbose) {
  LocalSweep result;
  const std::vector<SweepTask> tasks = sweep_tasks(sw);
  std::atomic<bool> stopped{false}, failed{false};
  std::exception_ptr failure;
  std::mutex mutex;
  int finished = 0;
  const auto t0 = std::chrono::steady_clock::now();
  // The settle tasks, then the flow tasks: a flow task would otherwise settle its member itself.
  // What is left: finished tasks, and settle tasks whose members are all done, are counted as
  // done at once (so an interrupted sweep's summary counts them too).
  std::vector<std::size_t> left[2];
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (task_needed(sw, out, tasks[i])) left[tasks[i].kind == SweepTask::Kind::Flow].push_back(i);
    else ++result.already_done, ++finished;
  }
  for (const SweepTask::Kind kind : {SweepTask::Kind::Settle, SweepTask::Kind::Flow}) {
    const std::vector<std::size_t>& todo = left[kind == SweepTask::Kind::Flow];
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t n; (n = next++) < todo.size();) {
        if (stopped || failed || (control.stop && control.stop->load())) return;
        const SweepTask& t = tasks[todo[n]];
        const auto start = std::chrono::steady_clock::now();
        try {
          const TaskOutcome o = run_sweep_task(sw, out, t, control);
          std::lock_guard lock(mutex);
          if (o == TaskOutcome::Stopped) {
            stopped = true;
            return;
          }
          ++finished;
          ++(o == TaskOutcome::AlreadyDone ? result.already_done : result.ran);
          if (verbose)
            console::progress("task %zu (%s) %s in %.1f s; %d of %zu tasks, %.0f s elapsed\n", todo[n],
                         t.describe(sw).c_str(), o == TaskOutcome::AlreadyDone ? "was done" : "done",
                         std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), finished,
                         tasks.size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          if (control.on_task_done) control.on_task_done(finished, static_cast<int>(tasks.size()));
        } catch (...) {
          std::lock_guard lock(mutex);
          if (!failure) failure = std::current_exception();
          failed = true;  // the other threads finish their task (or checkpoint on a stop) and take no more
        }
      }
    };
    std::vector<std::thread> pool = start_workers(std::max(1, threads), [&](int) { worker(); });
    for (auto& th : pool) th.join();
    if (failure) std::rethrow_exception(failure);
    if (stopped || (control.stop && control.stop->load())) return result;
  }
  result.complete = true;
  return result;
}

std::vector<ConfigReduction> reduce_sweep(const Sweep& sw, const std::string& out) {
  std::vector<ConfigReduction> report;
  for (int ci = 0; ci < static_cast<int>(sw.configs.size()); ++ci) {
    const SweepConfig& config = sw.configs[static_cast<std::size_t>(ci)];
    const Scenario s = config_scenario(sw, ci);
    const std::string dir = config_dir(out, config);
    // A configuration of an earlier one's scenario reduces that one's members.
    const int source = config.same_as >= 0 ? config.same_as : ci;
    const Scenario source_scenario = config_scenario(sw, source);
    const std::string source_dir = config_dir(out, sw.configs[static_cast<std::size_t>(source)]);
    ConfigReduction r;
    r.folder = config.folder;
    r.members = s.ensemble.members;
    EnsembleResult e;
    for (int k = 0; k < s.ensemble.members; ++k) {
      if (auto m = finished_member(source_dir, source_scenario, sw.backend, k)) {
        e.wall_seconds += m->wall_seconds;
        e.members.push_back(std::move(*m));
      } else {
        r.missing.push_back(k);
      }
    }
    e.reused = static_cast<int>(e.members.size());
    if (!e.members.empty()) {
      nlohmann::json summary = make_summary(s, sw.backend, e, 1);
      summary["wall_seconds"] = e.wall_seconds;
      summary["wall_seconds_note"] = "summed over the members: a sweep's tasks run independently, one core each";
      summary["members_expected"] = s.ensemble.members;
      summary["members_missing"] = r.missing;
      summary["complete"] = r.missing.empty();
      summary.erase("members_reused");  // of one silo run's process; a reduction reads every member from its file
      summary.erase("members_resumed_from_checkpoint");
      if (source != ci) summary["same_scenario_as"] = sw.configs[static_cast<std::size_t>(source)].folder;
      if (const RunRecord record = run_record(sw, config); !same_but_commit(dir + "/run.json", record.to_json())) record.write(dir);
      if (s.effects.sampling && !s.clogging.on()) write_file_atomically(dir + "/profile.csv", profile_csv(ensemble_profile(s, e)));
      if (const std::string a = avalanches_csv(s, e); !a.empty()) write_file_atomically(dir + "/avalanches.csv", a);
      if (const std::string field = field_csv(s, e); !field.empty()) write_file_atomically(dir + "/field.csv", field);
      if (!same_but_commit(dir + "/summary.json", summary)) write_file_atomically(dir + "/summary.json", summary.dump(2) + "\n");
      r.written = true;
    }
    report.push_back(std::move(r));
  }
  return report;
}

}  // namespace silo
