#include "src/cli/crosscheck_command.h"

#include <algorithm>
#include <cmath>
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
#include "src/core/silo_geometry.h"
#include "src/sim/backends.h"
#include "src/sim/ensemble.h"
#include "src/sim/results.h"
#include "src/sim/run_record.h"
#include "src/sim/outlet_profile.h"
#include "src/verify/crosscheck.h"
#include "src/verify/lammps_deck.h"
#include "src/verify/lammps_reference.h"
#include "src/verify/member_test.h"
#include "version.h"

namespace silo::cli {

namespace {

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// --detect Q=2% vy=2% phi=1%: relative effects by key.
std::vector<std::pair<std::string, double>> parse_effects(const std::vector<std::string>& detect) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& d : detect) {
    const auto eq = d.find('=');
    const std::string key = d.substr(0, eq);
    if (eq == std::string::npos || (key != "Q" && key != "vy" && key != "phi"))
      throw ScenarioError("--detect " + d + ": give Q=P%, vy=P% or phi=P%");
    std::string v = d.substr(eq + 1);
    const bool percent = !v.empty() && v.back() == '%';
    if (percent) v.pop_back();
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !(x > 0)) throw ScenarioError("--detect " + d + ": the effect must be a positive number");
    // A bare number is a fraction; above 1 it is surely a percentage without its sign.
    if (!percent && x >= 1)
      throw ScenarioError("--detect " + d + ": a bare number is a fraction (0.05 = 5%), so this is " + digits(100 * x) +
                          "%; write " + key + "=" + v + "% for " + v + "%, or " + key + "=" + digits(x / 100) + "");
    out.emplace_back(key, percent ? x / 100 : x);
  }
  return out;
}

// Each member's vector for the member-level test (outlet v_y and phi per bin, the discharge
// rate) and its scalars for the detectable differences.
struct MemberSummaries {
  std::vector<std::vector<double>> vectors;
  std::vector<double> rate, outlet_vy, outlet_phi;
};

MemberSummaries member_summaries(const Scenario& s, const EnsembleResult& e) {
  MemberSummaries out;
  const SiloGeometry g = silo_geometry(s);
  const OutletProfile profile(s, g);
  for (const auto& m : e.members) {
    const ProfileSums t = m.total();
    std::vector<double> v;
    double vy = 0, phi = 0;
    int n = 0;
    for (std::size_t b = 0; b < profile.bins().size(); ++b) {
      if (std::fabs(2 * (profile.bins()[b].x - s.silo.outlet.center) / s.silo.outlet.width) > 1 + 1e-9) continue;
      const double bin_vy = t.occupied[b] > 0 ? t.sum_mean_vy[b] / t.occupied[b] : NAN;
      const double bin_phi = t.snapshots > 0 ? t.sum_phi[b] / static_cast<double>(t.snapshots) : NAN;
      v.push_back(bin_vy), v.push_back(bin_phi);
      if (std::isfinite(bin_vy)) vy += bin_vy, phi += bin_phi, ++n;
    }
    const double rate = t.duration > 0 ? t.discharged / t.duration : NAN;
    v.push_back(rate);
    out.vectors.push_back(v), out.rate.push_back(rate);
    out.outlet_vy.push_back(n ? vy / n : NAN), out.outlet_phi.push_back(n ? phi / n : NAN);
  }
  return out;
}

}  // namespace

CLI::App* add_crosscheck_command(CLI::App& app, CrosscheckOptions& o) {
  auto* c = app.add_subcommand("crosscheck", "run a scenario on two backends and compare the outlet profiles and "
                                             "discharge rates statistically (exit 4 when they disagree)");
  c->add_option("scenario", o.file, "scenario JSON file")->required();
  c->add_option("--backends", o.backends, "two backends, e.g. native,box2d (default); native,lammps runs the second side "
                                          "in LAMMPS (Debian's lmp) with the same law, filling and reinsertion");
  c->add_option("--set", o.sets, "override a scenario key for both runs (repeatable)");
  c->add_option("--second-set", o.second_sets, "override a key for the second run only (a variant)");
  c->add_option("--out", o.out, "folder (default results/crosscheck_<name>)");
  c->add_option("--threads", o.threads, "members in parallel (default: all cores)")->check(thread_count());
  c->add_flag("--paired", o.paired, "run both sides from the same seeds and compare member by member (default: "
                                    "independent seeds, the second side's ensemble.seed + 1)");
  c->add_option("--detect", o.detect, "an effect the comparison must be able to see, relative: Q=2% (discharge rate), "
                                      "vy=2% or phi=1% (outlet means), or as a fraction, Q=0.02; too weak a comparison says so (exit 6)");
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
  const auto effects = parse_effects(o.detect);
  for (const auto& n : names)
    if (n != kLammpsBackend) make_backend(n, GrainState{}, BackendConfig{}, {}, nullptr);
  if (names[0] == kLammpsBackend)
    throw ScenarioError("--backends " + o.backends + ": lammps is the reference's partner, second: e.g. native,lammps");
  const Scenario a = parse_scenario(text, o.file, o.sets, solver_of(names[0]));
  // Before the second side, whose seed override an explicit scene would refuse.
  if (a.scene.given) throw ScenarioError(o.file + ": crosscheck compares silo runs, not explicit scenes");
  // Independent sides: the second from the next master seed, unless a --second-set names one.
  const bool seed_given = std::any_of(second.begin(), second.end(), [](const std::string& kv) { return kv.rfind("ensemble.seed=", 0) == 0; });
  if (!o.paired && !seed_given) second.push_back("ensemble.seed=" + std::to_string(a.ensemble.seed + 1));
  const Scenario b = parse_scenario(text, o.file, second, solver_of(names[1]));
  if (o.paired && a.ensemble.seed != b.ensemble.seed) throw ScenarioError("--paired: the two sides' ensemble.seed differ");
  for (const Scenario* s : {&a, &b})
    if (s->ensemble.members < 2)
      throw ScenarioError("ensemble.members = " + std::to_string(s->ensemble.members) +
                          ": a cross-check compares the members' scatter, so it needs at least 2 a side; a p-value below "
                          "0.05 takes at least 4 a side (6 with --paired)");
  if (names[1] == kLammpsBackend) {  // before the first side runs for minutes
    check_lammps_scenario(b);
    if (const std::string why = lammps_missing(); !why.empty()) throw std::runtime_error("lammps: " + why);
  }
  const std::string dir = o.out.empty() ? "results/crosscheck_" + a.name : o.out;
  require_output_folder(dir);
  const FolderLock lock = lock_output_folder(dir, "crosscheck");
  catch_stop_signals();
  // One folder, one comparison: a rerun with the same inputs continues it, other inputs are refused.
  nlohmann::json detect = nlohmann::json::object();
  for (const auto& [key, effect] : effects) detect[key] = effect;
  nlohmann::json inputs = {{"scenario_text", text}, {"backends", names}, {"set", o.sets}, {"second_set", o.second_sets},
                           {"paired", o.paired}};
  const std::string report_path = dir + "/crosscheck.json";
  if (std::filesystem::exists(report_path)) {
    std::ifstream in(report_path);
    const nlohmann::json old = nlohmann::json::parse(in, nullptr, false);
    // --detect changes no run: a rerun may ask about another effect.
    nlohmann::json old_inputs = old.is_discarded() ? nlohmann::json() : old.value("inputs", nlohmann::json());
    if (old_inputs.is_object()) old_inputs.erase("detect");
    if (old_inputs != inputs)
      throw ScenarioError("--out " + dir + " holds another cross-check (" + report_path +
                          "); choose another folder or remove that one");
  }
  inputs["detect"] = detect;  // as fractions: Q=5% is 0.05
  nlohmann::json report = {{"program", "silo-dem"}, {"git", kGitDescribe}, {"scenario_file", o.file}, {"inputs", inputs}};
  std::vector<std::vector<ProfileRow>> profiles;
  std::vector<MeanAndError> rates;
  std::vector<std::vector<std::vector<double>>> member_vectors;  // per side, per member: outlet v_y, phi, rate
  std::vector<std::vector<double>> member_rates, member_vy, member_phi;
  for (int k = 0; k < 2; ++k) {
    const Scenario& s = k == 0 ? a : b;
    const std::string sub = dir + "/" + names[static_cast<std::size_t>(k)] + (k == 1 && !o.second_sets.empty() ? "_variant" : "");
    EnsembleOptions opt;
    opt.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    opt.dir = sub;
    console::progress("crosscheck: %s on %s (%d members) ...\n", s.name.c_str(), names[static_cast<std::size_t>(k)].c_str(),
                 s.ensemble.members);
    const bool lammps = names[static_cast<std::size_t>(k)] == kLammpsBackend;
    // A silo-dem side is an ordinary run folder: its run.json lets `silo run --resume` continue
    // it, and SIGINT/SIGTERM checkpoint its running members (LAMMPS's members restart).
    if (!lammps)
      RunRecord{o.file, text, names[static_cast<std::size_t>(k)], k == 0 ? o.sets : second}.write(sub);
    opt.stop = &stop_flag();
    const EnsembleResult e = lammps ? run_lammps_ensemble(s, opt) : run_ensemble(s, names[static_cast<std::size_t>(k)], opt);
    if (e.interrupted || stop_flag().load()) {
      console::progress("interrupted: %s has %zu of %d members finished%s; rerun the same crosscheck to continue\n",
                        sub.c_str(), e.members.size(), s.ensemble.members,
                        lammps ? " (a LAMMPS member restarts)" : ", the running ones checkpointed");
      return stop_exit_code(130);
    }
    const auto summary = make_summary(s, names[static_cast<std::size_t>(k)], e, opt.threads);
    write_file_atomically(sub + "/summary.json", summary.dump(2) + "\n");
    profiles.push_back(ensemble_profile(s, e));
    write_file_atomically(sub + "/profile.csv", profile_csv(profiles.back()));
    rates.push_back(discharge_rate(e));
    const MemberSummaries ms = member_summaries(s, e);
    member_vectors.push_back(ms.vectors), member_rates.push_back(ms.rate), member_vy.push_back(ms.outlet_vy), member_phi.push_back(ms.outlet_phi);
    report["runs"].push_back({{"backend", names[static_cast<std::size_t>(k)]},
                              {"overrides", k == 0 ? o.sets : second},
                              {"folder", sub},
                              {"members", s.ensemble.members},
                              {"discharge_rate", rates.back().mean},
                              {"discharge_rate_stderr", rates.back().stderr_},
                              {"particle_steps_per_second", summary["particle_steps_per_second"]}});
    if (lammps) report["runs"].back()["lammps"] = {{"version", lammps_version(sub)}, {"decks", sub + "/lammps_runs"}};
  }
  const Comparison c = compare_profiles(profiles[0], rates[0], profiles[1], rates[1]);
  report["comparison"] = c.to_json();
  report["comparison"]["note"] = "chi2/dof treats the bins as independent; the verdict is the member-level test";
  const MemberTest mt = member_test(member_vectors[0], member_vectors[1], o.paired);
  report["member_test"] = mt.to_json();
  // The minimum detectable difference: at 80% power and 5% false alarms, relative to the first side.
  const nlohmann::json mdd = {{"Q", finite_or_null(minimum_detectable_relative(member_rates[0], member_rates[1], o.paired))},
                              {"vy", finite_or_null(minimum_detectable_relative(member_vy[0], member_vy[1], o.paired))},
                              {"phi", finite_or_null(minimum_detectable_relative(member_phi[0], member_phi[1], o.paired))},
                              {"meaning", "the smallest relative difference of the discharge rate Q, and of the outlet means of "
                                          "v_y and phi, found with 80% probability by a 5% two-sided t-test at this noise"}};
  report["minimum_detectable_difference"] = mdd;
  std::string weak;
  if (mt.smallest_p > 0.05)
    weak = "too few members: the smallest p-value " + digits(mt.smallest_p) + " these counts allow is above 0.05";
  for (const auto& [key, effect] : effects)
    if (!mdd[key].is_number() || mdd[key].get<double>() > effect)
      weak += std::string(weak.empty() ? "" : "; ") + "cannot detect " + key + " " + digits(100 * effect) +
              "% (detectable: " + (mdd[key].is_number() ? digits(100 * mdd[key].get<double>()) + "%" : "-") + ")";
  const bool agree = mt.p_value >= 0.05 && c.exact_differences == 0;
  const std::string verdict = !weak.empty() && agree ? "too_weak" : agree ? "agree" : "disagree";
  report["verdict"] = verdict;
  if (!weak.empty()) report["too_weak"] = weak;
  report["comparison"]["agree"] = agree;
  // A rigid solver is another model: how far it is from the reference is the result, not a verdict.
  const bool rigid = solver_of(names[0]) == Solver::Rigid || solver_of(names[1]) == Solver::Rigid;
  if (rigid) {
    report["comparison"].erase("agree");
    report["comparison"]["mode"] = "distance: a rigid solver against soft spheres is a different model; no verdict";
  }
  if (rigid) report.erase("verdict");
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
  console::out("crosscheck: member-level test p = %.3g (%s, %ld relabellings, %s), chi2/dof = %.3g over %d bins, "
               "discharge rate z = %.2f: %s\n",
               mt.p_value, o.paired ? "paired" : "independent seeds", mt.relabellings, mt.exhaustive ? "all" : "random",
               c.chi2_per_dof, c.dof, c.rate_z,
               rigid ? "DISTANCE (rigid solver: no verdict)" : verdict == "agree" ? "AGREE" : verdict == "disagree" ? "DISAGREE" : "TOO WEAK TO TELL");
  auto pct = [&](const char* k) { return mdd[k].is_number() ? digits(100 * mdd[k].get<double>()) + "%" : std::string("-"); };
  console::out("detectable (80%% power, 5%% false alarms): Q %s, outlet v_y %s, outlet phi %s%s%s\n", pct("Q").c_str(),
               pct("vy").c_str(), pct("phi").c_str(), weak.empty() ? "" : "; ", weak.c_str());
  if (c.exact_differences > 0)
    console::out("%s without error bars differ: no noise explains them\n", count_of(c.exact_differences, "bin", "bins").c_str());
  console::out("distance: discharge rate %+.1f%%, outlet v_y rms %.3g (%.1f%%), outlet phi rms %.3g (%.1f%%)\n",
              100 * c.rate_relative_difference, c.vy_rms_difference, 100 * c.vy_rms_relative, c.phi_rms_difference,
              100 * c.phi_rms_relative);
  console::out("report: %s/crosscheck.json\n", dir.c_str());
  if (rigid) return 0;
  return verdict == "agree" ? 0 : verdict == "disagree" ? 4 : 6;
}

}  // namespace silo::cli
