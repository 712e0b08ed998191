#include "src/cli/run_command.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "src/cli/common.h"
#include "src/cli/output_folder.h"
#include "src/core/atomic_file.h"
#include "src/core/console.h"
#include "src/sim/backends.h"
#include "src/sim/ensemble.h"
#include "src/sim/explicit_scene.h"
#include "src/sim/results.h"
#include "src/sim/run_record.h"

namespace silo::cli {

CLI::App* add_run_command(CLI::App& app, RunOptions& o) {
  auto* run_cmd = app.add_subcommand("run", "run a scenario and write DIR/profile.csv and DIR/summary.json");
  run_cmd->add_option("scenario", o.file, "scenario JSON file");
  run_cmd->add_option_function<std::string>("--backend", [&o](const std::string& b) { o.backend = b, o.backend_given = true; }, "native (the reference soft-sphere DEM, default), box2d (the same law, "
                                              "Box2D's broadphase) or box2d_rigid (Box2D's own rigid-body solver)");
  run_cmd->add_option("--set", o.sets, "override a scenario key, e.g. --set grains.count=2000 (repeatable)");
  run_cmd->add_option("--out", o.out_dir, "results folder (default: results/<scenario name>); rerunning into it "
                                          "keeps finished members and continues checkpointed ones");
  run_cmd->add_option("--resume", o.resume_dir, "continue the interrupted run in this results folder");
  run_cmd->add_option("--threads", o.threads, "threads (default: all cores): members run in parallel, and with fewer members than threads the rest go inside the members (the same results for any count)")
      ->check(thread_count());
  run_cmd->add_option("--checkpoint-minutes", o.checkpoint_minutes, "checkpoint each running member this often (0: off)")
      ->default_val(10)->check(in_range(0, 1e6));
  run_cmd->add_option("--checkpoint-steps", o.checkpoint_steps, "also checkpoint every N steps (0: off)")
      ->default_val(0)->check(in_range(0, 1e15));
  auto* trajectory = run_cmd->add_option("--trajectory", o.trajectory, "explicit scenes: write every grain's state to FILE and every "
                                                                       "contact's forces to FILE.contacts (CSV)");
  run_cmd->add_option("--every", o.every, "steps between trajectory records (default 1)")->check(in_range(1, 1e15))->needs(trajectory);
  run_cmd->add_option("--dump", o.dump_every, "member 0 writes VTK snapshots (ParaView: DIR/dump/grains.pvd) every N steps")
      ->check(in_range(1, 1e15));
  return run_cmd;
}



namespace {

// An explicit scene: short, deterministic, no members, no checkpoints.
int run_scene(const Scenario& s, const RunOptions& o) {
  if (!o.resume_dir.empty()) throw ScenarioError("--resume: explicit scenes are not checkpointed; run them again");
  if (o.every < 1) throw ScenarioError("--every must be >= 1, got " + std::to_string(o.every));
  const std::string dir = o.out_dir.empty() ? "results/" + s.name : o.out_dir;
  require_output_folder(dir);
  console::open_log(dir + "/run.log");
  const TrajectoryOptions traj{o.trajectory, o.every};
  const SceneResult r = run_explicit_scene(s, o.backend, traj);
  write_file_atomically(dir + "/summary.json", scene_summary(s, o.backend, r, traj).dump(2) + "\n");
  write_file_atomically(dir + "/final_state.csv", grains_csv(r.final_state));
  console::progress("scene %s: %ld steps in %.2f s, energy %.10g -> %.10g\n", s.name.c_str(), r.steps,
                 r.wall_seconds, r.energy_initial, r.energy_final);
  console::out("summary: %s/summary.json\nfinal state: %s/final_state.csv\n", dir.c_str(), dir.c_str());
  if (!o.trajectory.empty()) console::out("trajectory: %s and %s.contacts\n", o.trajectory.c_str(), o.trajectory.c_str());
  return 0;
}

}  // namespace

int run_command(RunOptions o) {
  RunRecord record;
  if (!o.resume_dir.empty()) {
    if (!o.file.empty() || !o.sets.empty())
      throw ScenarioError("--resume " + o.resume_dir + ": the scenario comes from the folder; give no scenario file or --set");
    if (!o.out_dir.empty() && o.out_dir != o.resume_dir)
      throw ScenarioError("--resume " + o.resume_dir + " continues in that folder; --out " + o.out_dir + " names another");
    record = RunRecord::read(o.resume_dir);
    if (o.backend_given && o.backend != record.backend)
      throw ScenarioError("--resume " + o.resume_dir + ": that run uses backend " + record.backend + ", not --backend " +
                          o.backend + "; start a new run in another folder to change it");
    o.out_dir = o.resume_dir;
  } else {
    if (o.file.empty()) throw ScenarioError("run: give a scenario file, or --resume DIR");
    refuse_repeated_keys(o.sets);
    record = {o.file, o.scenario_text.empty() ? read_text(o.file) : o.scenario_text, o.backend, o.sets};
  }
  make_backend(record.backend, GrainState{}, BackendConfig{}, {}, nullptr);  // an unknown backend fails before any work
  const Scenario s = parse_scenario(record.scenario_text, record.scenario_file, record.overrides, solver_of(record.backend));
  print_warnings(s);
  if (o.dump_every < 0) throw ScenarioError("--dump must be >= 1 (steps between snapshots), got " + std::to_string(o.dump_every));
  if (s.scene.given) {
    if (o.dump_every > 0) throw ScenarioError("--dump writes silo runs; record an explicit scene with --trajectory");
    return run_scene(s, o);
  }
  if (!o.trajectory.empty())
    throw ScenarioError("--trajectory records explicit scenes (scene.* keys); a silo run has thousands of grains per "
                        "member, see its summary.json and profile.csv");
  if (o.out_dir.empty()) o.out_dir = "results/" + s.name;
  if (o.threads <= 0) o.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  require_output_folder(o.out_dir);
  const FolderLock lock = lock_output_folder(o.out_dir, "run");
  console::open_log(o.out_dir + "/run.log");

  // One folder, one run: a folder holding another run's results is never mixed or overwritten.
  const std::string run_json = (std::filesystem::path(o.out_dir) / "run.json").string();
  if (o.resume_dir.empty() && std::filesystem::exists(run_json)) {
    const RunRecord old = RunRecord::read(o.out_dir);
    const Scenario previous = parse_scenario(old.scenario_text, old.scenario_file, old.overrides, solver_of(old.backend));
    if (previous.resolved != s.resolved || old.backend != record.backend)
      throw ScenarioError("--out " + o.out_dir + " holds the results of a different run (" + old.scenario_file +
                          ", backend " + old.backend + "); choose another folder or remove that one");
    console::progress("%s already holds this run: finished members are kept, the rest continues\n", o.out_dir.c_str());
  }
  record.write(o.out_dir);

  catch_stop_signals();
  console::progress("%s: %d grains, D = %g, e = %g, %s on %s, backend %s\n", s.name.c_str(), s.grains.count,
                 s.silo.outlet.width, s.silo.outlet.center, count_of(s.ensemble.members, "member", "members").c_str(),
                 count_of(o.threads, "thread", "threads").c_str(), record.backend.c_str());
  EnsembleOptions opt;
  opt.threads = o.threads;
  opt.verbose = true;
  opt.dir = o.out_dir;
  opt.checkpoint_minutes = o.checkpoint_minutes;
  opt.checkpoint_steps = o.checkpoint_steps;
  opt.stop = &stop_flag();
  opt.dump_every = o.dump_every;
  opt.settled_dir = o.settled_dir;
  opt.on_progress = o.on_progress;
  if (!o.settled_dir.empty()) std::filesystem::create_directories(o.settled_dir);
  const EnsembleResult e = run_ensemble(s, record.backend, opt);
  if (e.interrupted) {
    console::progress("interrupted: %zu of %d members finished, the running ones are checkpointed in %s; "
                 "continue with: silo run --resume %s\n", e.members.size(), s.ensemble.members, o.out_dir.c_str(),
                 o.out_dir.c_str());
    return stop_exit_code(130);
  }
  const auto summary = make_summary(s, record.backend, e, o.threads);
  for (std::size_t k = s.warnings.size(); k < summary["warnings"].size(); ++k)  // the scenario's were printed already
    console::warning("%s\n", summary["warnings"][k].get<std::string>().c_str());
  if (s.effects.sampling && !s.clogging.on()) write_file_atomically(o.out_dir + "/profile.csv", profile_csv(ensemble_profile(s, e)));
  if (const std::string a = avalanches_csv(s, e); !a.empty()) write_file_atomically(o.out_dir + "/avalanches.csv", a);
  if (const std::string field = field_csv(s, e); !field.empty()) write_file_atomically(o.out_dir + "/field.csv", field);
  write_file_atomically(o.out_dir + "/summary.json", summary.dump(2) + "\n");
  const auto& rate = summary["discharge_rate"];
  const auto number = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : NAN; };
  {
    // A run whose members were all reused computed nothing: no speed to report.
    const bool computed = e.reused < static_cast<int>(e.members.size());
    std::string speed = computed ? ", " : "";
    if (computed) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.3g particle-steps/s per member", summary["particle_steps_per_second"].get<double>());
      speed += buf;
    }
    if (s.clogging.on()) {
      const auto& c = summary["clogging"];
      console::progress("done in %.1f s%s%s: %s avalanches after the first, of %s grains on average\n", e.wall_seconds,
                        speed.c_str(), computed ? "" : " (every member reused from this folder)",
                        c["avalanches_counted"].dump().c_str(),
                        with_error(number(c["mean_avalanche_grains"]["value"]), number(c["mean_avalanche_grains"]["stderr"])).c_str());
    } else {
      console::progress("done in %.1f s%s%s: discharge rate %s grains/time%s\n", e.wall_seconds, speed.c_str(),
                        computed ? "" : " (every member reused from this folder)",
                        with_error(number(rate["value"]), number(rate["stderr"])).c_str(),
                        summary["jammed"].get<bool>() ? ", JAMMED (see summary.json)" : "");
      console::progress("error bars: %s\n", summary["error_estimate"].get<std::string>().c_str());
    }
  }
  if (s.clogging.on()) console::out("avalanches: %s/avalanches.csv\n", o.out_dir.c_str());
  else if (s.effects.sampling) console::out("profile: %s/profile.csv\n", o.out_dir.c_str());
  console::out("summary: %s/summary.json\n", o.out_dir.c_str());
  return 0;
}

}  // namespace silo::cli
