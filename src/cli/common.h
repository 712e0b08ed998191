#pragma once
// What several subcommands share: the stop signals, reading a scenario's text, its warnings.
#include <atomic>
#include <string>

#include <CLI/CLI.hpp>

#include "src/core/number_text.h"  // with_error, count_of
#include "src/sim/scenario.h"

namespace silo::cli {

// SIGINT and SIGTERM set stop_flag(); a stopped command returns 130, and main() turns that into
// 143 when the signal was SIGTERM (stop_exit_code).
void catch_stop_signals();
const std::atomic<bool>& stop_flag();
// For a caller embedding the commands (the Python module): clear the flag before a command, and
// set it as a signal would.
void reset_stop();
void request_stop();
int stop_exit_code(int rc);

// Option checks with short messages: a number in [lo, hi] ("must be in [1, 1024], got 0"), and a
// thread count (at least 1; more than the cores is allowed, with a warning on stderr).
CLI::Validator in_range(double lo, double hi);
CLI::Validator thread_count();


// A scenario or sweep path that does not exist here, and is relative, is looked for where an
// installed silo keeps them, <bin>/../share/silo-dem/ and its scenarios/: `silo run demo.json`
// and `silo run scenarios/demo.json` work from any folder after `cmake --install` or the .deb.
CLI::Validator installed_scenario();
void say_which_installed_scenarios();  // after parsing, when --quiet is known
// The folder of the installed scenarios, or "" for a silo run from its build folder.
std::string installed_data_folder();

// -q, --quiet on a subcommand: nothing but errors on the terminal (src/core/console.h).
void add_quiet_flag(CLI::App* command);

// A number > 0, said so in words (CLI11's PositiveNumber prints its range's 300-digit bounds).
CLI::Validator positive();

// A usage error with a hint: an unknown subcommand or option named with the nearest real one
// ("unknown subcommand 'runn' (did you mean 'run'?)"); "" when the error is of another kind.
std::string usage_hint(const CLI::App& app, int argc, char** argv);

std::string read_text(const std::string& path);  // bad input (ScenarioError) when unreadable
void print_warnings(const Scenario& s);           // on stderr, "silo: warning: ..."

}  // namespace silo::cli
