// silo: the command line. main() registers the subcommands (src/cli/, one file each), parses,
// dispatches, and turns errors into exit codes:
//   0 done; 1 failed (I/O, internal); 2 bad input (scenario, options, output folder);
//   3 numerically unstable (the diagnostic names the step, the grain and the cause);
//   4 crosscheck: the backends disagree; 5 reduce: tasks missing; 6 crosscheck: too weak to tell;
//   130 / 143 interrupted by SIGINT / SIGTERM after checkpointing (continue with --resume DIR).
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "src/cli/analysis_commands.h"
#include "src/cli/bench_command.h"
#include "src/cli/common.h"
#include "src/cli/crosscheck_command.h"
#include "src/cli/run_command.h"
#include "src/cli/study_command.h"
#include "src/cli/sweep_commands.h"
#include "src/cli/validate_commands.h"
#include "src/cli/verify_command.h"
#include "src/core/console.h"
#include "src/core/startup_cpus.h"
#include "src/sim/scenario.h"
#include "src/sim/stability_monitor.h"
#include "version.h"

int main(int argc, char** argv) {
  using namespace silo::cli;
  silo::remember_startup_cpus();  // for the worker threads (src/core/startup_cpus.h)
  CLI::App app{"silo-dem: soft-sphere DEM of granular discharge from a 2D silo (Bhateja & Jain 2021)", "silo"};
  app.set_version_flag("-V,--version", std::string(silo::kVersion) + " (" + silo::kGitDescribe + ")");
  app.require_subcommand(1);

  RunOptions run_opt;
  auto* run_cmd = add_run_command(app, run_opt);
  ValidateOptions validate_opt;
  auto* validate_cmd = add_validate_command(app, validate_opt);
  bool keys_markdown = false;
  auto* keys_cmd = add_keys_command(app, keys_markdown);
  CrosscheckOptions cc_opt;
  auto* cc_cmd = add_crosscheck_command(app, cc_opt);
  MovieCommandOptions movie_opt;
  auto* movie_cmd = add_movie_command(app, movie_opt);
  VerifyOptions verify_opt;
  auto* verify_cmd = add_verify_command(app, verify_opt);
  SweepCommandOptions sweep_opt;
  const SweepCommands sweep_cmds = add_sweep_commands(app, sweep_opt);
  BenchOptions bench_opt;
  auto* bench_cmd = add_bench_command(app, bench_opt);
  StudyCommandOptions study_opt;
  auto* study_cmd = add_study_command(app, study_opt);
  std::string plot_dir, export_dir;
  AnalyzeOptions analyze_opt;
  auto* analyze_cmd = add_analyze_command(app, analyze_opt);
  auto* plot_cmd = add_plot_command(app, plot_dir);
  auto* export_cmd = add_export_command(app, export_dir);
  for (auto* command : app.get_subcommands({})) {
    if (command != keys_cmd) add_quiet_flag(command);  // keys prints the list it is asked for, nothing else
    for (const char* name : {"scenario", "sweep"})
      if (auto* file = command->get_option_no_throw(name)) file->transform(installed_scenario());
  }
  silo::console::set_command_line(argc, argv);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // An unknown subcommand or option: name the nearest real one instead of CLI11's generic text.
    if (e.get_exit_code() != 0)
      if (const std::string hint = usage_hint(app, argc, argv); !hint.empty()) {
        silo::console::error("%s\n", hint.c_str());
        return 2;
      }
    const int rc = app.exit(e);  // prints the message, or the help or version asked for
    return rc == 0 ? 0 : 2;      // every usage error is bad input
  }
  say_which_installed_scenarios();
  try {
    if (run_cmd->parsed()) return run_command(run_opt);
    if (validate_cmd->parsed()) return validate_command(validate_opt);
    if (keys_cmd->parsed()) return keys_command(keys_markdown);
    if (verify_cmd->parsed()) return verify_command(verify_opt);
    if (cc_cmd->parsed()) return crosscheck_command(cc_opt);
    if (sweep_cmds.sweep->parsed() || sweep_cmds.task->parsed()) {
      catch_stop_signals();
      return stop_exit_code(sweep_cmds.sweep->parsed() ? sweep_command(sweep_opt, stop_flag()) : task_command(sweep_opt, stop_flag()));
    }
    if (sweep_cmds.reduce->parsed()) return reduce_command(sweep_opt);
    if (bench_cmd->parsed()) return bench_command(bench_opt);
    if (study_cmd->parsed()) return study_command(study_opt);
    if (analyze_cmd->parsed()) return analyze_command(analyze_opt);
    if (plot_cmd->parsed()) return plot_command(plot_dir);
    if (export_cmd->parsed()) return export_command(export_dir);
    if (movie_cmd->parsed()) return movie_command(movie_opt);
  } catch (const silo::ScenarioError& e) {
    silo::console::error("%s\n", e.what());
    return 2;
  } catch (const silo::InstabilityError& e) {
    silo::console::error("numerically unstable: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    silo::console::error("%s\n", e.what());
    return 1;
  }
  return 0;
}
