// silo: command-line entry point. Subcommands: run, validate, keys.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include <CLI/CLI.hpp>

#include "contact/linear_spring_dashpot.h"
#include "src/backend.h"
#include "src/ensemble.h"
#include "src/filling.h"
#include "src/results.h"
#include "src/scenario.h"
#include "version.h"

namespace {

using namespace silo;

void print_derived(const Scenario& s) {
  const double r_min = s.grains.diameter * (1 - s.grains.polydispersity) / 2;
  const double m_min = disc_mass(s.grains.density, r_min);
  const double tc_pair = contact_duration(s.contact, m_min / 2);
  const double tc_wall = contact_duration(s.walls, m_min);
  std::printf("grains: %d, fill height ~ %.1f (solid fraction %.2f assumed)\n", s.grains.count, s.silo.fill_height,
              kSettledSolidFraction);
  std::printf("outlet: D = %g, e = %g, s = %g (corners at x = %g and %g)\n", s.silo.outlet.width, s.silo.outlet.center,
              s.silo.outlet.gap_to_right_wall, s.silo.outlet.center - s.silo.outlet.width / 2,
              s.silo.outlet.center + s.silo.outlet.width / 2);
  std::printf("contact duration of the lightest pair: %.4g (%.1f steps); against a wall: %.4g (%.1f steps)\n", tc_pair,
              tc_pair / s.time.dt, tc_wall, tc_wall / s.time.dt);
  const double steps = (s.time.transient + s.time.duration) / s.time.dt;
  std::printf("per member: up to %.3g settling + %.3g flowing steps; %d members: up to %.3g particle-steps\n",
              s.filling.max_settle_time / s.time.dt, steps, s.ensemble.members,
              (s.filling.max_settle_time / s.time.dt + steps) * s.grains.count * s.ensemble.members);
}

int run(const std::string& file, const std::vector<std::string>& sets, const std::string& backend,
        std::string out_dir, int threads, bool quiet) {
  const Scenario s = load_scenario(file, sets);
  if (out_dir.empty()) out_dir = "results/" + s.name;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  make_backend(backend, GrainState{}, BackendConfig{}, {}, nullptr);  // reject an unknown backend before any work
  if (!quiet)
    std::fprintf(stderr, "[silo] %s: %d grains, D = %g, e = %g, %d member(s) on %d thread(s), backend %s\n", s.name.c_str(),
                 s.grains.count, s.silo.outlet.width, s.silo.outlet.center, s.ensemble.members, threads, backend.c_str());
  const EnsembleResult e = run_ensemble(s, backend, threads, !quiet);
  const auto summary = make_summary(s, backend, e, threads);
  write_file_atomically(out_dir + "/profile.csv", profile_csv(ensemble_profile(s, e)));
  write_file_atomically(out_dir + "/summary.json", summary.dump(2) + "\n");
  const auto& rate = summary["discharge_rate"];
  std::fprintf(stderr, "[silo] done in %.1f s: %.3g particle-steps/s per thread, discharge rate %s +- %s grains/time, %ld lost\n",
               e.wall_seconds, summary["particle_steps_per_second"].get<double>(), rate["value"].dump().c_str(),
               rate["stderr"].dump().c_str(), summary["grains_lost"].get<long>());
  std::fprintf(stderr, "[silo] error bars: %s\n", summary["error_estimate"].get<std::string>().c_str());
  std::printf("profile: %s/profile.csv\nsummary: %s/summary.json\n", out_dir.c_str(), out_dir.c_str());
  if (summary["grains_lost"].get<long>() != 0) {
    std::fprintf(stderr, "[silo] error: grains went through a wall; the results are not trustworthy (reduce time.dt)\n");
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"silo-dem: soft-sphere DEM of granular discharge from a 2D silo (Bhateja & Jain 2021)"};
  app.set_version_flag("--version", std::string(silo::kVersion) + " (" + silo::kGitDescribe + ")");
  app.require_subcommand(1);

  std::string file, backend = "native", out_dir;
  std::vector<std::string> sets;
  int threads = 0;
  bool quiet = false;

  auto* run_cmd = app.add_subcommand("run", "run a scenario and write DIR/profile.csv and DIR/summary.json");
  run_cmd->add_option("scenario", file, "scenario JSON file")->required();
  run_cmd->add_option("--backend", backend, "native (the reference soft-sphere DEM)");
  run_cmd->add_option("--set", sets, "override a scenario key, e.g. --set grains.count=2000 (repeatable)");
  run_cmd->add_option("--out", out_dir, "results folder (default: results/<scenario name>)");
  run_cmd->add_option("--threads", threads, "ensemble members run in parallel (default: all cores)");
  run_cmd->add_flag("--quiet", quiet, "no progress on stderr");

  auto* validate_cmd = app.add_subcommand("validate", "check a scenario (and overrides) without running it");
  validate_cmd->add_option("scenario", file, "scenario JSON file")->required();
  validate_cmd->add_option("--set", sets, "override a scenario key (repeatable)");

  auto* keys_cmd = app.add_subcommand("keys", "list every scenario key with its default");

  CLI11_PARSE(app, argc, argv);
  try {
    if (run_cmd->parsed()) return run(file, sets, backend, out_dir, threads, quiet);
    if (validate_cmd->parsed()) {
      const silo::Scenario s = silo::load_scenario(file, sets);
      std::printf("%s: valid\n", file.c_str());
      print_derived(s);
      std::printf("resolved scenario:\n%s\n", s.resolved.dump(2).c_str());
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
  } catch (const std::exception& e) {
    std::fprintf(stderr, "silo: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
