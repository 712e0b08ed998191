#pragma once
// The output folder must be writable before any work is done; otherwise it is bad input (exit 2).
#include <string>

#include "src/core/atomic_file.h"
#include "src/sim/scenario.h"

namespace silo::cli {

inline void require_output_folder(const std::string& dir) {
  try {
    require_writable_folder(dir);
  } catch (const std::exception& e) {
    throw ScenarioError(std::string("--out: ") + e.what());
  }
}

}  // namespace silo::cli
