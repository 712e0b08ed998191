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
// silo keys [--markdown]: a table for the terminal, or docs/SCENARIO_KEYS.md (a test keeps that
// page equal to this output).
CLI::App* add_keys_command(CLI::App& app, bool& markdown);
int keys_command(bool markdown);

}  // namespace silo::cli
