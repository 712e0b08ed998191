#pragma once
// What the binding files of the silo_dem module share: the scenario as Python holds it, the
// commands' signal handling, and the exceptions.
#include <csignal>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "src/sim/scenario.h"

namespace silo::python {

namespace py = pybind11;

// A scenario as the CLI sees one: its text, where it came from and the --set overrides, parsed.
struct PyScenario {
  std::string origin;  // the file, or the name a dict was given (Scenario.from_dict)
  std::string text;
  std::vector<std::string> overrides;  // "key=<JSON>", in order, one per key
  Scenario parsed;

  static PyScenario from_text(std::string text, std::string origin);
  void set(const std::string& key, const std::string& value_json);
  Scenario parse_for(const std::string& backend) const;  // the time-step rule of that backend
};

// While a command runs, SIGINT and SIGTERM set the commands' stop flag (src/cli/common.h) instead
// of reaching Python; the previous handlers come back after. A stopped command raises
// KeyboardInterrupt once it has checkpointed.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  static void raise_if_stopped(int rc);  // rc 130: KeyboardInterrupt

 private:
  struct sigaction old_int_, old_term_;
};

void bind_scenario(py::module_& m);
void bind_simulation(py::module_& m);

}  // namespace silo::python
