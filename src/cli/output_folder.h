#pragma once
// The folders a command writes into or reads from. Either is checked before any work is done
// (bad input, exit 2, otherwise), and then keeps the command's run.log (src/core/console.h).
#include <filesystem>
#include <initializer_list>
#include <string>

#include "src/core/atomic_file.h"
#include "src/core/console.h"
#include "src/sim/scenario.h"

namespace silo::cli {

// A folder to write results into: created when missing, refused when not writable.
inline void require_output_folder(const std::string& dir) {
  try {
    require_writable_folder(dir);
  } catch (const std::exception& e) {
    throw ScenarioError(std::string("--out: ") + e.what());
  }
  console::open_log(dir + "/run.log");
}

// A results folder a command reads (analyze, plot, movie, export): it must hold one of `markers`;
// `kind` says what such a folder is ("a sweep's or a run's results").
inline void require_results_folder(const std::string& dir, std::initializer_list<const char*> markers, const std::string& kind) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw ScenarioError(dir + ": no such folder");
  bool found = false;
  std::string names;
  for (const char* m : markers) {
    found = found || fs::exists(fs::path(dir) / m, ec);
    names += std::string(names.empty() ? "" : " or ") + m;
  }
  if (!found) throw ScenarioError(dir + ": not " + kind + " (it has no " + names + ")");
  require_output_folder(dir);
}

}  // namespace silo::cli
