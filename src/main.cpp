// silo: command-line entry point. Subcommands: run, validate, keys.
//
// Exit codes: 0 done; 1 failed (I/O, internal); 2 bad input (scenario, options, output folder);
// 3 numerically unstable (the diagnostic names the step, the grain and the cause);
// 4 crosscheck: the backends disagree; 130 / 143 interrupted by SIGINT / SIGTERM after
// checkpointing (continue with --resume DIR).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "src/core/atomic_file.h"
#include "src/sim/backends.h"
#include "src/analysis/analysis.h"
#include "src/core/backend.h"
#include "src/sim/ensemble.h"
#include "src/verify/crosscheck.h"
#include "src/sim/explicit_scene.h"
#include "src/report/figures.h"
#include "src/report/movie.h"
#include "src/sim/results.h"
#include "src/sim/scenario.h"
#include "src/core/startup_cpus.h"
#include "src/cli/bench_command.h"
#include "src/cli/study_command.h"
#include "src/cli/output_folder.h"
#include "src/cli/sweep_commands.h"
#include "src/sim/run_record.h"
#include "src/cluster/sweep.h"
#include "src/sim/stability_monitor.h"
#include "src/core/time_step.h"
#include "src/verify/verification.h"
#include "version.h"

namespace {

using namespace silo;
using silo::cli::require_output_folder;

std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_stop.store(true);
}

void print_derived(const Scenario& s, Solver solver) {
  const TimeStepBounds b = time_step_bounds(s.contact, s.walls, disc_mass(s.grains.density, s.smallest_radius));
  if (s.scene.given) {
    std::printf("explicit scene: %zu grains, %zu wall segments, gravity %g\n", s.scene.grains.size(), s.scene.walls.size(),
                s.gravity);
  } else {
    std::printf("grains: %d, fill height ~ %.1f (solid fraction %.2f assumed)\n", s.grains.count, s.silo.fill_height,
                kSettledSolidFraction);
    std::printf("outlet: D = %g, e = %g, s = %g (corners at x = %g and %g)\n", s.silo.outlet.width, s.silo.outlet.center,
                s.silo.outlet.gap_to_right_wall, s.silo.outlet.center - s.silo.outlet.width / 2,
                s.silo.outlet.center + s.silo.outlet.width / 2);
  }
  if (solver == Solver::Rigid) {
    std::printf("time step: dt = %g for Box2D's rigid solver (%d velocity, %d position iterations; no contact time "
                "to resolve, the soft-contact bounds do not apply)\n",
                s.time.dt, s.rigid.velocity_iterations, s.rigid.position_iterations);
  } else {
    std::printf("contact duration of the lightest pair: %.4g (%.1f steps); against a wall: %.4g (%.1f steps)\n",
                b.contact_duration_pair, b.contact_duration_pair / s.time.dt, b.contact_duration_wall,
                b.contact_duration_wall / s.time.dt);
    std::printf("time step: dt = %g; stability bound %.4g (%s); accuracy bound %.4g (%g steps per contact)\n", s.time.dt,
                b.stability, b.stability_limited_by.c_str(), b.accuracy, kMinStepsPerContact);
  }
  std::printf("fastest grain the scene allows: %.4g (%.3g smallest radii per step)\n", s.largest_speed,
              s.largest_speed * s.time.dt / s.smallest_radius);
  if (s.scene.given) {
    std::printf("steps: %.3g\n", s.time.duration / s.time.dt);
    return;
  }
  const double steps = (s.time.transient + s.time.duration) / s.time.dt;
  std::printf("per member: up to %.3g settling + %.3g flowing steps; %d members: up to %.3g particle-steps\n",
              s.filling.max_settle_time / s.time.dt, steps, s.ensemble.members,
              (s.filling.max_settle_time / s.time.dt + steps) * s.grains.count * s.ensemble.members);
}

void print_warnings(const Scenario& s) {
  for (const auto& w : s.warnings) std::fprintf(stderr, "silo: warning: %s\n", w.c_str());
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open scenario file");
  std::ostringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

struct RunOptions {
  std::string file, backend = "native", out_dir, resume_dir;
  std::vector<std::string> sets;
  int threads = 0;
  bool quiet = false;
  double checkpoint_minutes = 10;
  long checkpoint_steps = 0;
  std::string trajectory;
  long every = 1;
  long dump_every = 0;
  std::string scenario_text;  // silo sweep: the configuration's scenario (else read from `file`)
  std::string settled_dir;    // silo sweep: members share their settled silo there
};

// An explicit scene: short, deterministic, no members, no checkpoints.
int run_scene(const Scenario& s, const RunOptions& o) {
  if (!o.resume_dir.empty()) throw ScenarioError("--resume: explicit scenes are not checkpointed; run them again");
  if (o.every < 1) throw ScenarioError("--every must be >= 1, got " + std::to_string(o.every));
  const std::string dir = o.out_dir.empty() ? "results/" + s.name : o.out_dir;
  require_output_folder(dir);
  const TrajectoryOptions traj{o.trajectory, o.every};
  const SceneResult r = run_explicit_scene(s, o.backend, traj);
  write_file_atomically(dir + "/summary.json", scene_summary(s, o.backend, r, traj).dump(2) + "\n");
  write_file_atomically(dir + "/final_state.csv", grains_csv(r.final_state));
  if (!o.quiet)
    std::fprintf(stderr, "[silo] scene %s: %ld steps in %.2f s, energy %.10g -> %.10g\n", s.name.c_str(), r.steps,
                 r.wall_seconds, r.energy_initial, r.energy_final);
  std::printf("summary: %s/summary.json\nfinal state: %s/final_state.csv\n", dir.c_str(), dir.c_str());
  if (!o.trajectory.empty()) std::printf("trajectory: %s and %s.contacts\n", o.trajectory.c_str(), o.trajectory.c_str());
  return 0;
}

int run(RunOptions o) {
  RunRecord record;
  if (!o.resume_dir.empty()) {
    if (!o.file.empty() || !o.sets.empty())
      throw ScenarioError("--resume " + o.resume_dir + ": the scenario comes from the folder; give no scenario file or --set");
    record = RunRecord::read(o.resume_dir);
    o.out_dir = o.resume_dir;
  } else {
    if (o.file.empty()) throw ScenarioError("run: give a scenario file, or --resume DIR");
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

  // One folder, one run: a folder holding another run's results is never mixed or overwritten.
  const std::string run_json = (std::filesystem::path(o.out_dir) / "run.json").string();
  if (o.resume_dir.empty() && std::filesystem::exists(run_json)) {
    const RunRecord old = RunRecord::read(o.out_dir);
    const Scenario previous = parse_scenario(old.scenario_text, old.scenario_file, old.overrides, solver_of(old.backend));
    if (previous.resolved != s.resolved || old.backend != record.backend)
      throw ScenarioError("--out " + o.out_dir + " holds the results of a different run (" + old.scenario_file +
                          ", backend " + old.backend + "); choose another folder or remove that one");
    if (!o.quiet) std::fprintf(stderr, "[silo] %s already holds this run: finished members are kept, the rest continues\n", o.out_dir.c_str());
  }
  record.write(o.out_dir);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (!o.quiet)
    std::fprintf(stderr, "[silo] %s: %d grains, D = %g, e = %g, %d member(s) on %d thread(s), backend %s\n", s.name.c_str(),
                 s.grains.count, s.silo.outlet.width, s.silo.outlet.center, s.ensemble.members, o.threads,
                 record.backend.c_str());
  EnsembleOptions opt;
  opt.threads = o.threads;
  opt.verbose = !o.quiet;
  opt.dir = o.out_dir;
  opt.checkpoint_minutes = o.checkpoint_minutes;
  opt.checkpoint_steps = o.checkpoint_steps;
  opt.stop = &g_stop;
  opt.dump_every = o.dump_every;
  opt.settled_dir = o.settled_dir;
  if (!o.settled_dir.empty()) std::filesystem::create_directories(o.settled_dir);
  const EnsembleResult e = run_ensemble(s, record.backend, opt);
  if (e.interrupted) {
    std::fprintf(stderr, "[silo] interrupted: %zu of %d members finished, the running ones are checkpointed in %s; "
                 "continue with: silo run --resume %s\n", e.members.size(), s.ensemble.members, o.out_dir.c_str(),
                 o.out_dir.c_str());
    return g_signal == SIGTERM ? 143 : 130;
  }
  const auto summary = make_summary(s, record.backend, e, o.threads);
  if (s.effects.sampling) write_file_atomically(o.out_dir + "/profile.csv", profile_csv(ensemble_profile(s, e)));
  if (const std::string field = field_csv(s, e); !field.empty()) write_file_atomically(o.out_dir + "/field.csv", field);
  write_file_atomically(o.out_dir + "/summary.json", summary.dump(2) + "\n");
  const auto& rate = summary["discharge_rate"];
  std::fprintf(stderr, "[silo] done in %.1f s: %.3g particle-steps/s per member, discharge rate %s +- %s grains/time%s\n",
               e.wall_seconds, summary["particle_steps_per_second"].get<double>(), rate["value"].dump().c_str(),
               rate["stderr"].dump().c_str(), summary["jammed"].get<bool>() ? ", JAMMED (see summary.json)" : "");
  std::fprintf(stderr, "[silo] error bars: %s\n", summary["error_estimate"].get<std::string>().c_str());
  if (s.effects.sampling) std::printf("profile: %s/profile.csv\n", o.out_dir.c_str());
  std::printf("summary: %s/summary.json\n", o.out_dir.c_str());
  return 0;
}

// silo verify: the oblique impact over incidence angles, DEM against theory; a CSV and, with
// gnuplot installed, a figure.
int verify(const std::string& file, const std::vector<std::string>& sets, const std::string& backend, std::string dir,
           double step_deg) {
  const Scenario s = load_scenario(file, sets, solver_of(backend));
  print_warnings(s);
  if (dir.empty()) dir = "results/" + s.name;
  if (!(step_deg > 0 && step_deg <= 45)) throw ScenarioError("--step must be in (0, 45] degrees");
  if (!s.scene.given || s.scene.grains.size() != 1 || s.scene.walls.empty())
    throw ScenarioError(file + ": silo verify needs an explicit scene with one grain and a wall (e.g. "
                        "scenarios/verification/oblique_impact_wall.json)");
  require_output_folder(dir);
  std::vector<double> angles;
  for (double a = 0; a < 89.9; a += step_deg) angles.push_back(a);
  angles.push_back(89);
  const auto points = oblique_impact_sweep(s, backend, angles);
  double worst = 0;
  for (const auto& p : points)
    worst = std::max({worst, std::fabs(p.vt_dem - p.vt_theory), std::fabs(p.spin_dem - p.spin_theory),
                      std::fabs(p.vn_dem - p.vn_theory)});
  const std::string csv = dir + "/oblique_impact.csv";
  write_file_atomically(csv, oblique_csv(points));
  const std::string theory = dir + "/oblique_impact_theory.csv";
  write_file_atomically(theory, oblique_theory_csv(s, 12, 240));
  const std::string gp = dir + "/oblique_impact.gp";
  write_file_atomically(
      gp,
      "# gnuplot " + gp + "  (written by silo verify " + file + ")\n"
      "set terminal pngcairo size 900,600 font ',11'\nset output '" + dir + "/oblique_impact.png'\n"
      "set datafile separator ','\nset key top left\nset grid\n"
      "set xlabel 'incoming slip at the contact point / normal speed, u_{t0} / v_n  (0 to 89 degrees of incidence)'\n"
      "set ylabel 'change on rebound / v_n'\nset xrange [0:12]\n"
      "set title \"Oblique disc-wall impact: silo-dem (" + backend + ") against the analytic reference\\n"
      "dashpot-limited at small incidence, sliding (impulse = mu x integral |F_n|) at large\"\n"
      "plot '" + theory + "' skip 1 using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'tangential velocity, theory', \\\n"
      "     '" + csv + "' skip 1 using 2:($3-$2) with points pt 7 ps 1.2 lc rgb '#1f77b4' title 'tangential velocity, DEM', \\\n"
      "     '" + theory + "' skip 1 using 1:3 with lines lw 2 lc rgb '#d62728' title 'spin R omega, theory', \\\n"
      "     '" + csv + "' skip 1 using 2:5 with points pt 5 ps 1.2 lc rgb '#d62728' title 'spin R omega, DEM'\n");
  std::printf("oblique impact, %zu angles from 0 to 89 degrees: largest |DEM - theory| = %.3g v_n\n", points.size(), worst);
  std::printf("table: %s\n", csv.c_str());
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    if (std::system(("gnuplot '" + gp + "'").c_str()) != 0) throw std::runtime_error("gnuplot failed on " + gp);
    std::printf("figure: %s/oblique_impact.png\n", dir.c_str());
  } else {
    std::printf("figure: install gnuplot (apt-get install gnuplot-nox), then run: gnuplot %s\n", gp.c_str());
  }
  return 0;
}

// silo crosscheck: the scenario on two backends (or one backend with a variant), compared
// statistically (src/verify/crosscheck.h). Exit 0 when they agree, 4 when they do not.
struct CrosscheckOptions {
  std::string file, out, backends = "native,box2d";
  std::vector<std::string> sets, second_sets;
  int threads = 0;
};

int crosscheck(const CrosscheckOptions& o) {
  std::vector<std::string> names;
  for (std::stringstream in(o.backends); in.good();) {
    std::string b;
    std::getline(in, b, ',');
    if (!b.empty()) names.push_back(b);
  }
  if (names.size() == 1) names.push_back(names.front());
  if (names.size() != 2) throw ScenarioError("--backends: give two, e.g. native,box2d (or one, with --second-set)");
  const std::string text = read_text(o.file);
  std::vector<std::string> second = o.sets;
  second.insert(second.end(), o.second_sets.begin(), o.second_sets.end());
  for (const auto& n : names) make_backend(n, GrainState{}, BackendConfig{}, {}, nullptr);
  const Scenario a = parse_scenario(text, o.file, o.sets, solver_of(names[0]));
  const Scenario b = parse_scenario(text, o.file, second, solver_of(names[1]));
  if (a.scene.given) throw ScenarioError(o.file + ": crosscheck compares silo runs, not explicit scenes");
  const std::string dir = o.out.empty() ? "results/crosscheck_" + a.name : o.out;
  require_output_folder(dir);
  nlohmann::json report = {{"program", "silo-dem"}, {"git", kGitDescribe}, {"scenario_file", o.file}};
  std::vector<std::vector<ProfileRow>> profiles;
  std::vector<MeanAndError> rates;
  for (int k = 0; k < 2; ++k) {
    const Scenario& s = k == 0 ? a : b;
    const std::string sub = dir + "/" + names[static_cast<std::size_t>(k)] + (k == 1 && !o.second_sets.empty() ? "_variant" : "");
    EnsembleOptions opt;
    opt.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    opt.dir = sub;
    std::fprintf(stderr, "[silo] crosscheck: %s on %s (%d members) ...\n", s.name.c_str(), names[static_cast<std::size_t>(k)].c_str(),
                 s.ensemble.members);
    const EnsembleResult e = run_ensemble(s, names[static_cast<std::size_t>(k)], opt);
    const auto summary = make_summary(s, names[static_cast<std::size_t>(k)], e, opt.threads);
    write_file_atomically(sub + "/summary.json", summary.dump(2) + "\n");
    profiles.push_back(ensemble_profile(s, e));
    write_file_atomically(sub + "/profile.csv", profile_csv(profiles.back()));
    rates.push_back(discharge_rate(e));
    report["runs"].push_back({{"backend", names[static_cast<std::size_t>(k)]},
                              {"overrides", k == 0 ? o.sets : second},
                              {"folder", sub},
                              {"members", s.ensemble.members},
                              {"discharge_rate", rates.back().mean},
                              {"discharge_rate_stderr", rates.back().stderr_},
                              {"particle_steps_per_second", summary["particle_steps_per_second"]}});
  }
  const Comparison c = compare_profiles(profiles[0], rates[0], profiles[1], rates[1]);
  report["comparison"] = c.to_json();
  // A rigid solver is another model: how far it is from the reference is the result, not a verdict.
  const bool rigid = solver_of(names[0]) == Solver::Rigid || solver_of(names[1]) == Solver::Rigid;
  if (rigid) {
    report["comparison"].erase("agree");
    report["comparison"]["mode"] = "distance: a rigid solver against soft spheres is a different model; no verdict";
  }
  if (a.ensemble.members < 2)
    report["warning"] = "one member: error bars from time blocks underestimate the scatter; use ensemble.members >= 2";
  write_file_atomically(dir + "/crosscheck.json", report.dump(2) + "\n");
  const std::string gp = dir + "/crosscheck.gp";
  write_file_atomically(gp, "set terminal pngcairo size 900,500 font ',11'\nset output '" + dir + "/crosscheck.png'\n"
                            "set datafile separator ','\nset xlabel 'xhat = 2 (x - e) / D'\nset ylabel 'v_y'\nset key bottom right\n"
                            "set title 'crosscheck: outlet v_y, " + names[0] + " against " + names[1] + "'\n"
                            "plot '" + dir + "/" + names[0] + "/profile.csv' skip 1 using 2:3:4 with yerrorlines title '" + names[0] +
                            "', '" + report["runs"][1]["folder"].get<std::string>() + "/profile.csv' skip 1 using 2:3:4 with yerrorlines title '" +
                            names[1] + (o.second_sets.empty() ? "" : " (variant)") + "'\n");
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) (void)!std::system(("gnuplot '" + gp + "'").c_str());
  std::printf("crosscheck: chi2/dof = %.3g over %d bins (threshold %.3g), worst %s (z = %.2f), discharge rate z = %.2f: %s\n",
              c.chi2_per_dof, c.dof, c.threshold, c.worst_bin.c_str(), c.worst_z, c.rate_z,
              rigid ? "DISTANCE (rigid solver: no verdict)" : c.agree ? "AGREE" : "DISAGREE");
  std::printf("distance: discharge rate %+.1f%%, outlet v_y rms %.3g (%.1f%%), outlet phi rms %.3g (%.1f%%)\n",
              100 * c.rate_relative_difference, c.vy_rms_difference, 100 * c.vy_rms_relative, c.phi_rms_difference,
              100 * c.phi_rms_relative);
  std::printf("report: %s/crosscheck.json\n", dir.c_str());
  return rigid || c.agree ? 0 : 4;
}

// silo analyze: the paper's fits and the collapse metric over a sweep (or one run).
int analyze_command(const std::string& dir) {
  std::vector<std::string> missing;
  const auto members = read_results(dir, &missing);
  if (members.empty()) throw ScenarioError(dir + ": no finished configuration to analyze");
  nlohmann::json fits = analyze(members);
  fits["source"] = dir;
  fits["missing"] = missing;
  write_file_atomically(dir + "/fits.json", fits.dump(2) + "\n");
  std::string report = analysis_report(fits);
  if (!missing.empty()) {
    report += "\nNot finished yet, left out:";
    for (const auto& m : missing) report += " " + m;
    report += "\n";
  }
  write_file_atomically(dir + "/report.md", report);
  std::printf("%s", report.c_str());
  std::printf("\nfits: %s/fits.json\nreport: %s/report.md\n", dir.c_str(), dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  silo::remember_startup_cpus();  // for the worker threads (src/core/startup_cpus.h)
  CLI::App app{"silo-dem: soft-sphere DEM of granular discharge from a 2D silo (Bhateja & Jain 2021)"};
  app.set_version_flag("--version", std::string(silo::kVersion) + " (" + silo::kGitDescribe + ")");
  app.require_subcommand(1);

  RunOptions o;
  auto* run_cmd = app.add_subcommand("run", "run a scenario and write DIR/profile.csv and DIR/summary.json");
  run_cmd->add_option("scenario", o.file, "scenario JSON file");
  run_cmd->add_option("--backend", o.backend, "native (the reference soft-sphere DEM, default), box2d (the same law, "
                                              "Box2D's broadphase) or box2d_rigid (Box2D's own rigid-body solver)");
  run_cmd->add_option("--set", o.sets, "override a scenario key, e.g. --set grains.count=2000 (repeatable)");
  run_cmd->add_option("--out", o.out_dir, "results folder (default: results/<scenario name>); rerunning into it "
                                          "keeps finished members and continues checkpointed ones");
  run_cmd->add_option("--resume", o.resume_dir, "continue the interrupted run in this results folder");
  run_cmd->add_option("--threads", o.threads, "threads (default: all cores): members run in parallel, and with fewer members than threads the rest go inside the members (the same results for any count)");
  run_cmd->add_option("--checkpoint-minutes", o.checkpoint_minutes, "checkpoint each running member this often (0: off)")
      ->default_val(10)->check(CLI::NonNegativeNumber);
  run_cmd->add_option("--checkpoint-steps", o.checkpoint_steps, "also checkpoint every N steps (0: off)")
      ->default_val(0)->check(CLI::NonNegativeNumber);
  run_cmd->add_option("--trajectory", o.trajectory, "explicit scenes: write every grain's state to FILE and every "
                                                    "contact's forces to FILE.contacts (CSV)");
  run_cmd->add_option("--every", o.every, "steps between trajectory records (default 1)");
  run_cmd->add_option("--dump", o.dump_every, "member 0 writes VTK snapshots (ParaView: DIR/dump/grains.pvd) every N steps");
  run_cmd->add_flag("--quiet", o.quiet, "no progress on stderr");

  std::string file;
  std::vector<std::string> sets;
  auto* validate_cmd = app.add_subcommand("validate", "check a scenario (and overrides) without running it");
  validate_cmd->add_option("scenario", file, "scenario JSON file")->required();
  validate_cmd->add_option("--set", sets, "override a scenario key (repeatable)");
  std::string validate_backend = "native";
  validate_cmd->add_option("--backend", validate_backend, "check the time step for this backend (default native)");

  auto* keys_cmd = app.add_subcommand("keys", "list every scenario key with its default");

  CrosscheckOptions cc;
  auto* cc_cmd = app.add_subcommand("crosscheck", "run a scenario on two backends and compare the outlet profiles and "
                                                  "discharge rates statistically (exit 4 when they disagree)");
  cc_cmd->add_option("scenario", cc.file, "scenario JSON file")->required();
  cc_cmd->add_option("--backends", cc.backends, "two backends, e.g. native,box2d (default)");
  cc_cmd->add_option("--set", cc.sets, "override a scenario key for both runs (repeatable)");
  cc_cmd->add_option("--second-set", cc.second_sets, "override a key for the second run only (a variant)");
  cc_cmd->add_option("--out", cc.out, "folder (default results/crosscheck_<name>)");
  cc_cmd->add_option("--threads", cc.threads, "members in parallel (default: all cores)");

  std::string movie_dir;
  MovieOptions movie;
  auto* movie_cmd = app.add_subcommand("movie", "render DIR/dump (a run with --dump) into DIR/movie.mp4 and DIR/last_frame.png");
  movie_cmd->add_option("results", movie_dir, "results folder of silo run --dump")->required();
  movie_cmd->add_option("--fps", movie.fps, "frames per second (default 25)")->check(CLI::PositiveNumber);
  movie_cmd->add_option("--from", movie.from, "first simulated time shown");
  movie_cmd->add_option("--to", movie.to, "last simulated time shown");
  movie_cmd->add_option("--height", movie.height, "frame height in pixels (default 720)")->check(CLI::Range(64, 4320));
  movie_cmd->add_option("--top", movie.top, "highest y shown (default: the first frame's top grain + 2)");

  std::string verify_backend = "native", verify_out;
  double verify_step = 5;
  auto* verify_cmd = app.add_subcommand("verify", "sweep an oblique-impact scene (one grain, one wall) over the angle "
                                                  "of incidence and compare with the analytic answer");
  verify_cmd->add_option("scenario", file, "explicit scene, e.g. scenarios/verification/oblique_impact_wall.json")->required();
  verify_cmd->add_option("--set", sets, "override a scenario key (repeatable)");
  verify_cmd->add_option("--backend", verify_backend, "native");
  verify_cmd->add_option("--out", verify_out, "folder for oblique_impact.csv/.gp/.png (default results/<name>)");
  verify_cmd->add_option("--step", verify_step, "angle step in degrees (default 5)");

  cli::SweepCommandOptions sweep_opt;
  const cli::SweepCommands sweep_cmds = cli::add_sweep_commands(app, sweep_opt);
  cli::BenchOptions bench_opt;
  auto* bench_cmd = cli::add_bench_command(app, bench_opt);
  cli::StudyCommandOptions study_opt;
  auto* study_cmd = cli::add_study_command(app, study_opt);

  std::string analyze_dir;
  auto* analyze_cmd = app.add_subcommand("analyze", "fit the paper's equations (7)-(14) and the Beverloo law, measure the "
                                                    "collapse; writes DIR/fits.json and DIR/report.md");
  analyze_cmd->add_option("results", analyze_dir, "a sweep's folder (or one run's)")->required();

  std::string plot_dir;
  auto* plot_cmd = app.add_subcommand("plot", "draw the paper's figures (PNG and SVG, gnuplot) into DIR/figures from a "
                                              "sweep's results (runs silo analyze first when fits.json is missing)");
  plot_cmd->add_option("results", plot_dir, "a sweep's folder (or one run's)")->required();

  CLI11_PARSE(app, argc, argv);
  try {
    if (run_cmd->parsed()) return run(o);
    if (validate_cmd->parsed()) {
      silo::make_backend(validate_backend, silo::GrainState{}, silo::BackendConfig{}, {}, nullptr);
      const silo::Scenario s = silo::load_scenario(file, sets, silo::solver_of(validate_backend));
      print_warnings(s);
      std::printf("%s: valid\n", file.c_str());
      print_derived(s, silo::solver_of(validate_backend));
      std::printf("resolved scenario:\n%s\n", s.resolved.dump(2).c_str());
      return 0;
    }
    if (verify_cmd->parsed()) return verify(file, sets, verify_backend, verify_out, verify_step);
    if (cc_cmd->parsed()) return crosscheck(cc);
    if (sweep_cmds.sweep->parsed() || sweep_cmds.task->parsed()) {
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      const int rc = sweep_cmds.sweep->parsed() ? cli::sweep_command(sweep_opt, g_stop) : cli::task_command(sweep_opt, g_stop);
      return rc == 130 && g_signal == SIGTERM ? 143 : rc;
    }
    if (sweep_cmds.reduce->parsed()) return cli::reduce_command(sweep_opt);
    if (bench_cmd->parsed()) return cli::bench_command(bench_opt);
    if (study_cmd->parsed()) return cli::study_command(study_opt);
    if (analyze_cmd->parsed()) return analyze_command(analyze_dir);
    if (plot_cmd->parsed()) {
      if (!std::filesystem::exists(plot_dir + "/fits.json")) analyze_command(plot_dir);
      const PlotResult r = plot_results(plot_dir);
      for (const auto& f : r.drawn) std::printf("figure: %s.png (.svg, .gp)\n", f.c_str());
      for (const auto& f : r.skipped) std::printf("skipped %s\n", f.c_str());
      return 0;
    }
    if (movie_cmd->parsed()) {
      const MovieResult m = make_movie(movie_dir, movie);
      std::printf("movie: %s (%d frames, %dx%d, %g frames/s)\nlast frame: %s\n", m.mp4.c_str(), m.frames, m.width, m.height,
                  movie.fps, m.png.c_str());
      return 0;
    }
    if (keys_cmd->parsed()) {
      for (const auto& k : silo::scenario_keys())
        std::printf("%-34s %-10s %s\n", k.path.c_str(), k.default_value.dump().c_str(), k.help.c_str());
      return 0;
    }
  } catch (const silo::ScenarioError& e) {
    std::fprintf(stderr, "silo: error: %s\n", e.what());
    return 2;
  } catch (const silo::InstabilityError& e) {
    std::fprintf(stderr, "silo: error: numerically unstable: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "silo: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
