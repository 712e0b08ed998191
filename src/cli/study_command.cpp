#include "src/cli/study_command.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "src/cli/common.h"
#include "src/cli/output_folder.h"
#include "src/core/atomic_file.h"
#include "src/core/console.h"
#include "src/report/figures.h"
#include "src/sim/scenario.h"
#include "src/verify/accuracy_study.h"
#include "src/verify/convergence.h"
#include "version.h"

namespace silo::cli {

CLI::App* add_study_command(CLI::App& app, StudyCommandOptions& o) {
  auto* c = app.add_subcommand("study", "studies; 'study accuracy SCENARIO': how the outlet profile, the fitted alpha1 and nu and the "
                                        "discharge rate change with the time step, the stiffness, the backend and the averaging, "
                                        "against a fine reference, and what each costs; 'study convergence SCENARIO': the "
                                        "step's deterministic errors (restitution, energy drift, trajectory, divergence) "
                                        "against steps per contact, for the scenario's contact law");
  c->add_option("kind", o.kind, "accuracy or convergence")->required()->check(CLI::IsMember({"accuracy", "convergence"}));
  c->add_option("scenario", o.file, "scenario JSON file (a silo), e.g. scenarios/demo.json")->required();
  c->add_option("--set", o.sets, "override a scenario key for every run (repeatable), e.g. --set ensemble.members=4");
  c->add_option("--only", o.only, "only these groups: time, stiffness, backend (repeatable; default all)")
      ->check(CLI::IsMember({"time", "stiffness", "backend"}));
  c->add_option("--out", o.out, "folder (default results/study_accuracy_<name>)");
  c->add_option("--threads", o.threads, "threads (default: all cores)")->check(thread_count());
  c->add_flag("--plan", o.plan, "list the runs and stop");
  return c;
}

namespace {

int convergence_command(const StudyCommandOptions& o) {
  const Scenario base = load_scenario(o.file, o.sets);
  ConvergenceOptions co;
  co.law = base.contact;
  if (o.plan) {
    for (double n : co.steps_per_contact) console::out("steps per contact %g: restitution, energy drift, trajectory error\n", n);
    console::out("steps per contact 15: divergence time\n");
    return 0;
  }
  const std::string out = o.out.empty() ? "results/study_convergence_" + base.name : o.out;
  require_output_folder(out);
  const auto points = convergence_study(co);
  nlohmann::json j = {{"program", "silo-dem"}, {"version", kVersion}, {"git", kGitDescribe}, {"study", "convergence"},
                      {"scenario_file", o.file}, {"overrides", o.sets}, {"contact", base.resolved.at("contact")},
                      {"points", nlohmann::json::array()}};
  for (const auto& p : points) j["points"].push_back(p.to_json());
  const std::string md = convergence_markdown(points);
  write_file_atomically(out + "/convergence.json", j.dump(2) + "\n");
  write_file_atomically(out + "/convergence.md", md);
  console::out("%s\nwritten: %s/convergence.{json,md}\n", md.c_str(), out.c_str());
  return 0;
}

}  // namespace

int study_command(const StudyCommandOptions& o) {
  refuse_repeated_keys(o.sets);
  if (o.kind == "convergence") return convergence_command(o);
  const StudyPlan plan = accuracy_plan(o.file, o.sets, o.only);
  const Scenario base = load_scenario(o.file, o.sets);
  if (o.plan) {
    for (const auto& v : plan.variants) {
      console::out("%-12s %-28s %-12s", v.group.c_str(), v.label.c_str(), v.backend.c_str());
      for (const auto& x : v.sets) console::out(" --set %s", x.c_str());
      console::out("\n");
    }
    for (const auto& r : plan.refused) console::out("refused: %s\n", r.c_str());
    return 0;
  }
  const std::string out = o.out.empty() ? "results/study_accuracy_" + base.name : o.out;
  require_output_folder(out);
  StudyOptions so;
  so.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  so.verbose = true;
  const StudyResult r = run_accuracy_study(o.file, o.sets, plan, so);
  nlohmann::json points = nlohmann::json::array(), effort = nlohmann::json::array();
  for (const auto& p : r.points) points.push_back(p.to_json());
  for (const auto& p : r.effort) effort.push_back(p.to_json());
  const nlohmann::json j = {{"program", "silo-dem"},
                            {"version", kVersion},
                            {"git", kGitDescribe},
                            {"study", "accuracy"},
                            {"scenario_file", o.file},
                            {"overrides", o.sets},
                            {"scenario", base.resolved},
                            {"threads", so.threads},
                            {"machine_threads", std::thread::hardware_concurrency()},
                            {"fit_parameters", {r.p1_name, r.p2_name}},
                            {"reference", "the first point: the native backend at dt / 4"},
                            {"points", points},
                            {"averaging_effort", effort},
                            {"refused", r.refused}};
  const std::string md = accuracy_markdown(r);
  write_file_atomically(out + "/accuracy.json", j.dump(2) + "\n");
  write_file_atomically(out + "/accuracy.csv", accuracy_csv(r));
  write_file_atomically(out + "/accuracy.md", md);
  write_file_atomically(out + "/accuracy_plot.dat", accuracy_plot_data(r));
  std::string figure = " (no gnuplot: accuracy_plot.dat only)";
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    const std::string figure_base = out + "/accuracy_plot";
    draw_gnuplot(figure_base, accuracy_plot_script(r, figure_base + ".dat"), "1100,800");
    figure = ", accuracy_plot.{png,svg,gp}";
  }
  console::out("%s\nwritten: %s/accuracy.{json,csv,md}%s\n", md.c_str(), out.c_str(), figure.c_str());
  return 0;
}

}  // namespace silo::cli
