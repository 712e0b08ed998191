// The extension silo_dem._core: the CLI's commands (run, sweep, crosscheck, analyze) called with
// the GIL released, so that silo_dem.run is silo run (the same files, the same bits).
#include <mutex>
#include <optional>

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "python/bindings.h"
#include "src/cli/analysis_commands.h"
#include "src/cli/common.h"
#include "src/cli/crosscheck_command.h"
#include "src/cli/run_command.h"
#include "src/cli/sweep_commands.h"
#include "src/core/console.h"
#include "src/sim/stability_monitor.h"
#include "version.h"

namespace silo::python {

StopSignals::StopSignals() {
  sigaction(SIGINT, nullptr, &old_int_);
  sigaction(SIGTERM, nullptr, &old_term_);
  cli::reset_stop();
  cli::catch_stop_signals();
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

void StopSignals::raise_if_stopped(int rc) {
  if (rc != 130 && !cli::stop_flag().load()) return;
  PyErr_SetNone(PyExc_KeyboardInterrupt);
  throw py::error_already_set();
}

namespace {

// The log's header names the call, as the CLI's names its command line.
void name_call(const std::string& call) {
  std::string copy = "python: silo_dem." + call;
  char* argv[] = {copy.data()};
  console::set_command_line(1, argv);
}

void check_exit(int rc, const std::string& command, const std::string& dir) {
  StopSignals::raise_if_stopped(rc);
  if (rc != 0) throw std::runtime_error(command + " ended with exit code " + std::to_string(rc) + "; see " + dir + "/run.log");
}

// A Python progress callable called by a command: with the GIL taken; an exception it raises is
// kept, to be raised once the command returns, and stops the command (its members checkpoint).
struct PythonProgress {
  const std::function<void(py::dict)>& callable;
  std::optional<py::error_already_set> error;
  template <class Fill>
  void operator()(Fill fill) {
    py::gil_scoped_acquire gil;
    if (error) return;
    try {
      py::dict d;
      fill(d);
      callable(d);
    } catch (py::error_already_set& e) {
      error = std::move(e);
      cli::request_stop();
    }
  }
};

// Runs `command` with the GIL released and the stop signals caught; errors from a Python callback
// it invoked come back here.
template <class F>
int without_gil(F&& command, std::optional<py::error_already_set>& callback_error) {
  int rc = 0;
  try {
    StopSignals signals;
    py::gil_scoped_release release;
    rc = command();
  } catch (...) {
    console::close_log();
    throw;
  }
  console::close_log();  // the next command's messages go to its own folder's log
  if (callback_error) throw std::move(*callback_error);
  return rc;
}

int run(const PyScenario* p, const std::string& out, bool resume, int threads, const std::string& backend,
        double checkpoint_minutes, bool quiet, const std::function<void(py::dict)>& progress) {
  console::set_quiet(quiet);
  name_call("run(" + (resume ? "resume=" + out : p ? p->origin : std::string("None")) + ")");
  cli::RunOptions o;
  o.out_dir = out;
  if (resume) {  // the folder holds the scenario and the backend
    o.resume_dir = out;
  } else {
    if (!p) throw ScenarioError("run: give a scenario, or resume=True with out= an interrupted run's folder");
    o.file = p->origin, o.scenario_text = p->text, o.sets = p->overrides;
    o.backend = backend, o.backend_given = true;
  }
  o.threads = threads;
  o.checkpoint_minutes = checkpoint_minutes;
  PythonProgress report{progress};
  if (progress)
    o.on_progress = [&](const EnsembleProgress& e) {
      report([&](py::dict& d) {
        d["members_done"] = e.members_done, d["members"] = e.members;
        d["simulated_time"] = e.simulated_time, d["elapsed_seconds"] = e.elapsed_seconds;
      });
    };
  const int rc = without_gil([&] { return cli::run_command(o); }, report.error);
  check_exit(rc, "silo run", out);
  return rc;
}

int sweep(const std::string& file, const std::string& out, int threads, bool quiet,
          const std::function<void(py::dict)>& progress) {
  console::set_quiet(quiet);
  name_call("sweep(" + file + ")");
  cli::SweepCommandOptions o;
  o.file = file, o.out = out, o.threads = threads;
  PythonProgress report{progress};
  std::mutex once;  // tasks end on several threads
  if (progress)
    o.on_task_done = [&](int done, int tasks) {
      std::lock_guard lock(once);
      report([&](py::dict& d) { d["tasks_done"] = done, d["tasks"] = tasks; });
    };
  const int rc = without_gil([&] { return cli::sweep_command(o, cli::stop_flag()); }, report.error);
  check_exit(rc, "silo sweep", out);
  return rc;
}

// 0 agree, 4 disagree, 6 too weak to tell (the CLI's exit codes): all answers, none raises.
int crosscheck(const std::string& file, const std::vector<std::string>& sets, const std::vector<std::string>& second_sets,
               const std::string& out, const std::string& backends, int threads, bool paired,
               const std::vector<std::string>& detect, bool quiet) {
  console::set_quiet(quiet);
  name_call("crosscheck(" + file + ")");
  cli::CrosscheckOptions o;
  o.file = file, o.sets = sets, o.second_sets = second_sets, o.out = out, o.backends = backends;
  o.threads = threads, o.paired = paired, o.detect = detect;
  std::optional<py::error_already_set> none;
  const int rc = without_gil([&] { return cli::crosscheck_command(o); }, none);
  StopSignals::raise_if_stopped(rc);
  if (rc != 0 && rc != 4 && rc != 6) check_exit(rc, "silo crosscheck", out);
  return rc;
}

int analyze(const std::string& dir, bool quiet) {
  console::set_quiet(quiet);
  name_call("analyze(" + dir + ")");
  cli::AnalyzeOptions o;
  o.dir = dir;
  o.print_report = !quiet;
  std::optional<py::error_already_set> none;
  const int rc = without_gil([&] { return cli::analyze_command(o); }, none);
  check_exit(rc, "silo analyze", dir);
  return rc;
}

}  // namespace

}  // namespace silo::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  using namespace silo::python;
  m.doc() = "silo-dem's engine and commands (use the package silo_dem)";
  m.attr("__version__") = silo::kVersion;
  m.attr("git_describe") = silo::kGitDescribe;
  // The CLI's bad-input and numerical-failure errors (its exit codes 2 and 3), by name.
  static py::exception<silo::ScenarioError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  static py::exception<silo::InstabilityError> instability_error(m, "InstabilityError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const silo::ScenarioError& e) {
      PyErr_SetString(scenario_error.ptr(), e.what());
    } catch (const silo::InstabilityError& e) {
      PyErr_SetString(instability_error.ptr(), (std::string("numerically unstable: ") + e.what()).c_str());
    }
  });
  bind_scenario(m);
  bind_simulation(m);
  m.def("run", &run, py::arg("scenario"), py::arg("out"), py::arg("resume"), py::arg("threads"), py::arg("backend"),
        py::arg("checkpoint_minutes"), py::arg("quiet"), py::arg("progress"));
  m.def("sweep", &sweep, py::arg("file"), py::arg("out"), py::arg("threads"), py::arg("quiet"), py::arg("progress"));
  m.def("crosscheck", &crosscheck, py::arg("file"), py::arg("sets"), py::arg("second_sets"), py::arg("out"),
        py::arg("backends"), py::arg("threads"), py::arg("paired"), py::arg("detect"), py::arg("quiet"));
  m.def("analyze", &analyze, py::arg("dir"), py::arg("quiet"));
}
