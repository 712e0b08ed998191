#pragma once
// What several subcommands share: the stop signals, reading a scenario's text, its warnings.
#include <atomic>
#include <string>

#include "src/sim/scenario.h"

namespace silo::cli {

// SIGINT and SIGTERM set stop_flag(); a stopped command returns 130, and main() turns that into
// 143 when the signal was SIGTERM (stop_exit_code).
void catch_stop_signals();
const std::atomic<bool>& stop_flag();
int stop_exit_code(int rc);

std::string read_text(const std::string& path);  // bad input (ScenarioError) when unreadable
void print_warnings(const Scenario& s);           // on stderr, "silo: warning: ..."

}  // namespace silo::cli
