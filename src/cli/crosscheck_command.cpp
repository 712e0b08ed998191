#include "src/cli/crosscheck_command.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "src/cli/common.h"
#include "src/cli/output_folder.h"
#include "src/core/atomic_file.h"
#include "src/core/console.h"
#include "src/sim/backends.h"
#include "src/sim/ensemble.h"
#include "src/sim/results.h"
#include "src/verify/crosscheck.h"
#include "version.h"

namespace silo::cli {

CLI::App* add_crosscheck_command(CLI::App& app, CrosscheckOptions& o) {
  auto* c = app.add_subcommand("crosscheck", "run a scenario on two backends and compare the outlet profiles and "
                                             "discharge rates statistically (exit 4 when they disagree)");
  c->add_option("scenario", o.file, "scenario JSON file")->required();
  c->add_option("--backends", o.backends, "two backends, e.g. native,box2d (default)");
  c->add_option("--set", o.sets, "override a scenario key for both runs (repeatable)");
  c->add_option("--second-set", o.second_sets, "override a key for the second run only (a variant)");
  c->add_option("--out", o.out, "folder (default results/crosscheck_<name>)");
  c->add_option("--threads", o.threads, "members in parallel (default: all cores)")->check(thread_count());
  return c;
}


int crosscheck_command(const CrosscheckOptions& o) {
  std::vector<std::string> names;
  for (std::stringstream in(o.backends); in.good();) {
    std::string b;
    std::getline(in, b, ',');
    if (!b.empty()) names.push_back(b);
  }
  if (names.size() == 1) names.push_back(names.front());
  if (names.size() != 2) throw ScenarioError("--backends: give two, e.g. native,box2d (or one, with --second-set)");
  if (names[0] == names[1] && o.second_sets.empty())
    throw ScenarioError("--backends " + o.backends + " compares " + names[0] + " with itself; give two backends, or one "
                        "with --second-set KEY=VALUE for a variant");
  refuse_repeated_keys(o.sets);
  refuse_repeated_keys(o.second_sets, "--second-set");
  const std::string text = read_text(o.file);
  std::vector<std::string> second = o.sets;
  second.insert(second.end(), o.second_sets.begin(), o.second_sets.end());
  for (const auto& n : names) make_backend(n, GrainState{}, BackendConfig{}, {}, nullptr);
  const Scenario a = parse_scenario(text, o.file, o.sets, solver_of(names[0]));
  const Scenario b = parse_scenario(text, o.file, second, solver_of(names[1]));
  if (a.scene.given) throw ScenarioError(o.file + ": crosscheck compares silo runs, not explicit scenes");
  const std::string dir = o.out.empty() ? "results/crosscheck_" + a.name : o.out;
  require_output_folder(dir);
  // One folder, one comparison: a rerun with the same inputs continues it, other inputs are refused.
  const nlohmann::json inputs = {{"scenario_text", text}, {"backends", names}, {"set", o.sets}, {"second_set", o.second_sets}};
  const std::string report_path = dir + "/crosscheck.json";
  if (std::filesystem::exists(report_path)) {
    std::ifstream in(report_path);
    const nlohmann::json old = nlohmann::json::parse(in, nullptr, false);
    if (old.is_discarded() || !old.contains("inputs") || old["inputs"] != inputs)
      throw ScenarioError("--out " + dir + " holds another cross-check (" + report_path +
                          "); choose another folder or remove that one");
  }
  nlohmann::json report = {{"program", "silo-dem"}, {"git", kGitDescribe}, {"scenario_file", o.file}, {"inputs", inputs}};
  std::vector<std::vector<ProfileRow>> profiles;
  std::vector<MeanAndError> rates;
  for (int k = 0; k < 2; ++k) {
    const Scenario& s = k == 0 ? a : b;
    const std::string sub = dir + "/" + names[static_cast<std::size_t>(k)] + (k == 1 && !o.second_sets.empty() ? "_variant" : "");
    EnsembleOptions opt;
    opt.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    opt.dir = sub;
    console::progress("crosscheck: %s on %s (%d members) ...\n", s.name.c_str(), names[static_cast<std::size_t>(k)].c_str(),
                 s.ensemble.members);
    const EnsembleResult e = run_ensemble(s, names[static_cast<std::size_t>(k)], opt);
    const auto summary = make_summary(s, names[static_cast<std::size_t>(k)], e, opt.threads);
    write_file_atomically(sub + "/summary.json", summary.dump(2) + "\n");
    profiles.push_back(ensemble_profile(s, e));
    write_file_atomically(sub + "/profile.csv", profile_csv(profiles.back()));
    rates.push_back(discharge_rate(e));
    report["runs"].push_back({{"backend", names[static_cast<std::size_t>(k)]},
                              {"overrides", k == 0 ? o.sets : second},
                              {"folder", sub},
                              {"members", s.ensemble.members},
                              {"discharge_rate", rates.back().mean},
                              {"discharge_rate_stderr", rates.back().stderr_},
                              {"particle_steps_per_second", summary["particle_steps_per_second"]}});
  }
  const Comparison c = compare_profiles(profiles[0], rates[0], profiles[1], rates[1]);
  report["comparison"] = c.to_json();
  // A rigid solver is another model: how far it is from the reference is the result, not a verdict.
  const bool rigid = solver_of(names[0]) == Solver::Rigid || solver_of(names[1]) == Solver::Rigid;
  if (rigid) {
    report["comparison"].erase("agree");
    report["comparison"]["mode"] = "distance: a rigid solver against soft spheres is a different model; no verdict";
  }
  if (a.ensemble.members < 2)
    report["warning"] = "one member: error bars from time blocks underestimate the scatter; use ensemble.members >= 2";
  write_file_atomically(dir + "/crosscheck.json", report.dump(2) + "\n");
  const std::string gp = dir + "/crosscheck.gp";
  write_file_atomically(gp, "set terminal pngcairo size 900,500 font ',11'\nset output '" + dir + "/crosscheck.png'\n"
                            "set datafile separator ','\nset xlabel 'xhat = 2 (x - e) / D'\nset ylabel 'v_y'\nset key bottom right\n"
                            "set title 'crosscheck: outlet v_y, " + names[0] + " against " + names[1] + "'\n"
                            "plot '" + dir + "/" + names[0] + "/profile.csv' skip 1 using 2:3:4 with yerrorlines title '" + names[0] +
                            "', '" + report["runs"][1]["folder"].get<std::string>() + "/profile.csv' skip 1 using 2:3:4 with yerrorlines title '" +
                            names[1] + (o.second_sets.empty() ? "" : " (variant)") + "'\n");
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) (void)!std::system(("gnuplot '" + gp + "'").c_str());
  console::out("crosscheck: chi2/dof = %.3g over %d bins (threshold %.3g), worst %s (z = %.2f), discharge rate z = %.2f: %s\n",
              c.chi2_per_dof, c.dof, c.threshold, c.worst_bin.c_str(), c.worst_z, c.rate_z,
              rigid ? "DISTANCE (rigid solver: no verdict)" : c.agree ? "AGREE" : "DISAGREE");
  if (c.exact_differences > 0)
    console::out("%s without error bars differ: no noise explains them\n", count_of(c.exact_differences, "bin", "bins").c_str());
  console::out("distance: discharge rate %+.1f%%, outlet v_y rms %.3g (%.1f%%), outlet phi rms %.3g (%.1f%%)\n",
              100 * c.rate_relative_difference, c.vy_rms_difference, 100 * c.vy_rms_relative, c.phi_rms_difference,
              100 * c.phi_rms_relative);
  console::out("report: %s/crosscheck.json\n", dir.c_str());
  return rigid || c.agree ? 0 : 4;
}

}  // namespace silo::cli
