#include "src/cli/analysis_commands.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include "src/analysis/analysis.h"
#include "src/analysis/clogging_analysis.h"
#include "src/cli/common.h"
#include "src/cli/output_folder.h"
#include "src/core/atomic_file.h"
#include "src/core/console.h"
#include "src/report/export.h"
#include "src/report/figures.h"
#include "src/sim/scenario.h"

namespace silo::cli {

namespace {

// A choice among named values, shown in --help as its names: {up_to_1d,nearer_than_1d}.
template <class E>
std::string choice_names(const std::map<std::string, E>& names);
template <class E>
CLI::Validator choices(const std::map<std::string, E>& names) {
  return CLI::Validator(
      [names](std::string& v) -> std::string {
        const auto it = names.find(v);
        if (it == names.end()) return "must be one of " + choice_names(names) + ", got '" + v + "'";
        v = std::to_string(static_cast<int>(it->second));  // the enum's value, which CLI11 then stores
        return "";
      },
      "");
}
template <class E>
std::string choice_names(const std::map<std::string, E>& names) {
  std::vector<std::pair<E, std::string>> by_value;
  for (const auto& [k, v] : names) by_value.emplace_back(v, k);
  std::sort(by_value.begin(), by_value.end());
  std::string s;
  for (const auto& [v, k] : by_value) s += (s.empty() ? "{" : ",") + k;
  return s + "}";
}

}  // namespace

CLI::App* add_analyze_command(CLI::App& app, AnalyzeOptions& o) {
  auto* c = app.add_subcommand("analyze", "fit the paper's equations (7)-(14) and the Beverloo law, measure the "
                                          "collapse (per hopper angle too); of a clogging run, the avalanche statistics; "
                                          "writes DIR/fits.json and DIR/report.md");
  c->add_option("results", o.dir, "a sweep's folder (or one run's)")->required();
  const std::map<std::string, Conventions::WallRule> walls{{"up_to_1d", Conventions::WallRule::up_to_1d},
                                                           {"nearer_than_1d", Conventions::WallRule::nearer_than_1d}};
  c->add_option("--wall-rule", o.conventions.wall_rule,
                "s = 0: leave out the bins up to 1 d from the wall (up_to_1d, the paper's), or nearer than 1 d")
      ->transform(choices(walls))->type_name(choice_names(walls));
  const std::map<std::string, Conventions::BinVelocity> readings{{"snapshot_mean", Conventions::BinVelocity::snapshot_mean},
                                                                  {"pooled", Conventions::BinVelocity::pooled}};
  c->add_option("--bin-velocity", o.conventions.bin_velocity,
                "Eq. (5): each snapshot's bin mean, then over snapshots (snapshot_mean, the paper's), or all grain-samples pooled")
      ->transform(choices(readings))->type_name(choice_names(readings));
  const std::map<std::string, Conventions::Weights> weights{{"blocks", Conventions::Weights::blocks},
                                                            {"members", Conventions::Weights::members},
                                                            {"unweighted", Conventions::Weights::unweighted}};
  c->add_option("--weights", o.conventions.weights,
                "fit weights: errors over members x time blocks with the autocorrelation time (blocks, default), over "
                "members (members), or none (unweighted)")
      ->transform(choices(weights))->type_name(choice_names(weights));
  c->add_flag("--shrink-covariance", o.conventions.shrink_covariance,
              "scale the parameter errors by chi2/dof also when it is below 1");
  c->add_flag_callback("--no-phi0-error", [&o] { o.conventions.phi0_error = false; }, "take phi0 as exact in Eqs. (11), (12)");
  const std::map<std::string, Conventions::CornerBins> corners{{"keep", Conventions::CornerBins::keep},
                                                                {"drop", Conventions::CornerBins::drop}};
  c->add_option("--corner-bins", o.conventions.corner_bins,
                "the bins straddling an outlet corner: fitted like the others (keep, default) or left out (drop)")
      ->transform(choices(corners))->type_name(choice_names(corners));
  const std::map<std::string, Conventions::Phi0> phi0{{"centre", Conventions::Phi0::centre}, {"peak", Conventions::Phi0::peak}};
  c->add_option("--phi0", o.conventions.phi0,
                "phi0 that scales phi: at the outlet centre, interpolated (centre, default), or the highest bin in the outlet (peak)")
      ->transform(choices(phi0))->type_name(choice_names(phi0));
  const std::map<std::string, Conventions::Members> members{{"all", Conventions::Members::all},
                                                            {"steady", Conventions::Members::steady}};
  c->add_option("--members", o.conventions.members,
                "every finished member (all, default), or only those the stationarity test does not flag (steady)")
      ->transform(choices(members))->type_name(choice_names(members));
  c->add_flag("--compare", o.compare,
              "also fit with each alternative convention: DIR/conventions.md and conventions.json, side by side");
  return c;
}

namespace {

nlohmann::json analyze_folder(const std::string& dir, const Conventions& conv, std::vector<std::string>& missing) {
  missing.clear();
  const auto members = read_results(dir, &missing, conv);
  if (members.empty()) throw ScenarioError(dir + ": no finished configuration to analyze");
  nlohmann::json fits = analyze(members);
  fits["source"] = dir;
  fits["missing"] = missing;
  return fits;
}

}  // namespace

// silo analyze: the paper's fits and the collapse metric over a sweep (or one run).
int analyze_command(const AnalyzeOptions& o) {
  const std::string& dir = o.dir;
  require_results_folder(dir, {"sweep.json", "summary.json"}, "a sweep's or a run's results");
  if (is_clogging_results(dir)) {  // the clogging protocol's avalanches, not the outlet profiles
    const nlohmann::json a = analyze_clogging(dir);
    write_file_atomically(dir + "/fits.json", a.dump(2) + "\n");
    const std::string report = clogging_report(a);
    write_file_atomically(dir + "/report.md", report);
    if (o.print_report) console::out("%s\n", report.c_str());
    console::out("fits: %s/fits.json\nreport: %s/report.md\n", dir.c_str(), dir.c_str());
    return 0;
  }
  std::vector<std::string> missing;
  nlohmann::json fits = analyze_folder(dir, o.conventions, missing);
  // --compare: every alternative convention, and from the readings the paper leaves open each
  // parameter's systematic spread, which the report's verdicts then include.
  std::vector<std::pair<ConventionVariant, nlohmann::json>> variants;
  if (o.compare) {
    std::vector<std::string> ignored;
    for (const auto& v : convention_variants()) variants.emplace_back(v, analyze_folder(dir, v.conventions, ignored));
    add_systematics(fits, variants);
  }
  write_file_atomically(dir + "/fits.json", fits.dump(2) + "\n");
  std::string report = analysis_report(fits);
  if (!missing.empty()) {
    report += "\nLeft out (not finished yet, or every member jammed):";
    for (const auto& m : missing) report += " " + m;
    report += "\n";
  }
  write_file_atomically(dir + "/report.md", report);
  if (o.print_report) console::out("%s\n", report.c_str());
  console::out("fits: %s/fits.json\nreport: %s/report.md\n", dir.c_str(), dir.c_str());
  if (o.compare) {
    nlohmann::json all = nlohmann::json::array();
    for (const auto& [v, f] : variants)
      all.push_back({{"label", v.label}, {"reading", v.reading}, {"conventions", f["conventions"]}, {"parameters", f["parameters"]}});
    write_file_atomically(dir + "/conventions.json", all.dump(2) + "\n");
    write_file_atomically(dir + "/conventions.md", conventions_report(variants));
    console::out("conventions compared: %s/conventions.md\n", dir.c_str());
  }
  return 0;
}

CLI::App* add_plot_command(CLI::App& app, std::string& dir) {
  auto* c = app.add_subcommand("plot", "draw the paper's figures (PNG and SVG, gnuplot) into DIR/figures from a "
                                       "sweep's results (runs silo analyze first when fits.json is missing)");
  c->add_option("results", dir, "a sweep's folder (or one run's)")->required();
  return c;
}

int plot_command(const std::string& dir) {
  require_results_folder(dir, {"sweep.json", "summary.json"}, "a sweep's or a run's results");
  if (!std::filesystem::exists(dir + "/fits.json")) {
    AnalyzeOptions defaults;
    defaults.dir = dir;
    defaults.print_report = false;  // plot draws, and names what it drew and wrote
    analyze_command(defaults);
  }
  const PlotResult r = plot_results(dir);
  for (const auto& f : r.drawn) console::out("figure: %s.png (.svg, .gp)\n", f.c_str());
  for (const auto& f : r.skipped) console::out("skipped %s\n", f.c_str());
  return 0;
}

CLI::App* add_movie_command(CLI::App& app, MovieCommandOptions& o) {
  auto* c = app.add_subcommand("movie", "render DIR/dump (a run with --dump) into DIR/movie.mp4 and DIR/last_frame.png");
  c->add_option("results", o.dir, "results folder of silo run --dump")->required();
  c->add_option("--fps", o.movie.fps, "frames per second (default 25)")->check(positive());
  c->add_option("--from", o.movie.from, "first simulated time shown");
  c->add_option("--to", o.movie.to, "last simulated time shown");
  c->add_option("--height", o.movie.height, "frame height in pixels (default 720)")->check(CLI::Range(64, 4320));
  c->add_option("--top", o.movie.top, "highest y shown (default: the first frame's top grain + 2)");
  return c;
}

int movie_command(const MovieCommandOptions& o) {
  require_results_folder(o.dir, {"dump/grains.pvd"}, "a run with VTK snapshots (silo run --dump N)");
  const MovieResult m = make_movie(o.dir, o.movie);
  console::out("movie: %s (%d frames, %dx%d, %g frames/s)\nlast frame: %s\n", m.mp4.c_str(), m.frames, m.width, m.height,
              o.movie.fps, m.png.c_str());
  return 0;
}

CLI::App* add_export_command(CLI::App& app, std::string& dir) {
  auto* c = app.add_subcommand("export", "write DIR/export/profiles.csv (every configuration's outlet profile, one tidy table "
                                         "with the paper's scalings) and each time-averaged field as DIR/export/field_*.vti (ParaView)");
  c->add_option("results", dir, "a sweep's folder (or one run's)")->required();
  return c;
}

int export_command(const std::string& dir) {
  require_results_folder(dir, {"sweep.json", "summary.json"}, "a sweep's or a run's results");
  const ExportResult r = export_results(dir);
  console::out("profiles: %s (%s, %ld rows)\n",
               r.profiles.c_str(), count_of(r.configurations, "configuration", "configurations").c_str(), r.rows);
  for (const auto& f : r.fields) console::out("field: %s\n", f.c_str());
  return 0;
}

}  // namespace silo::cli
