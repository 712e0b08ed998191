#pragma once
// silo validate SCENARIO [--set k=v ...] [--backend B]: check a scenario without running it, and
// print what it implies (contact times, time-step bounds, cost); silo keys: every scenario key.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace silo::cli {

struct ValidateOptions {
  std::string file, backend = "native";
  std::vector<std::string> sets;
};

CLI::App* add_validate_command(CLI::App& app, ValidateOptions& o);
int validate_command(const ValidateOptions& o);
CLI::App* add_keys_command(CLI::App& app);
int keys_command();

}  // namespace silo::cli
