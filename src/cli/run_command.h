#pragma once
// silo run SCENARIO [--out DIR] [--resume DIR] [--backend B] [--set k=v ...]: a silo's ensemble
// (profile.csv, field.csv, summary.json, run.json), or an explicit scene (summary.json,
// final_state.csv, --trajectory). Interrupted runs checkpoint and continue with --resume.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include "src/sim/ensemble.h"  // EnsembleProgress

namespace silo::cli {

struct RunOptions {
  std::string file, backend = "native", out_dir, resume_dir;
  std::vector<std::string> sets;
  int threads = 0;
  bool backend_given = false;  // --resume refuses a --backend other than the folder's
  double checkpoint_minutes = 10;
  long checkpoint_steps = 0;
  std::string trajectory;
  long every = 1;
  long dump_every = 0;
  std::string scenario_text;  // silo sweep: the configuration's scenario (else read from `file`)
  std::string settled_dir;    // silo sweep: members share their settled silo there
  std::function<void(const EnsembleProgress&)> on_progress;  // the Python module's progress
};

CLI::App* add_run_command(CLI::App& app, RunOptions& o);
int run_command(RunOptions o);

}  // namespace silo::cli
