#include "src/cli/verify_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "src/cli/common.h"
#include "src/cli/output_folder.h"
#include "src/core/atomic_file.h"
#include "src/core/console.h"
#include "src/sim/backends.h"
#include "src/verify/verification.h"

namespace silo::cli {

CLI::App* add_verify_command(CLI::App& app, VerifyOptions& o) {
  auto* c = app.add_subcommand("verify", "sweep an oblique-impact scene (one grain, one wall) over the angle "
                                         "of incidence and compare with the analytic answer");
  c->add_option("scenario", o.file, "explicit scene, e.g. scenarios/verification/oblique_impact_wall.json")->required();
  c->add_option("--set", o.sets, "override a scenario key (repeatable)");
  c->add_option("--backend", o.backend, "backend that runs the impacts: native (default), box2d or box2d_rigid");
  c->add_option("--out", o.out, "folder for oblique_impact.csv/.gp/.png (default results/<name>)");
  c->add_option("--step", o.step, "angle step in degrees (default 5)");
  return c;
}

// silo verify: the oblique impact over incidence angles, DEM against theory; a CSV and, with
// gnuplot installed, a figure.
int verify_command(const VerifyOptions& o) {
  const std::string& file = o.file;
  const std::vector<std::string>& sets = o.sets;
  const std::string& backend = o.backend;
  std::string dir = o.out;
  const double step_deg = o.step;
  refuse_repeated_keys(sets);
  const Scenario s = load_scenario(file, sets, solver_of(backend));
  print_warnings(s);
  if (dir.empty()) dir = "results/" + s.name;
  if (!(step_deg > 0 && step_deg <= 45)) throw ScenarioError("--step must be in (0, 45] degrees");
  if (!s.scene.given || s.scene.grains.size() != 1 || s.scene.walls.empty())
    throw ScenarioError(file + ": silo verify needs an explicit scene with one grain and a wall (e.g. "
                        "scenarios/verification/oblique_impact_wall.json)");
  require_output_folder(dir);
  std::vector<double> angles;
  for (double a = 0; a < 89.9; a += step_deg) angles.push_back(a);
  angles.push_back(89);
  const auto points = oblique_impact_sweep(s, backend, angles);
  double worst = 0;
  for (const auto& p : points)
    worst = std::max({worst, std::fabs(p.vt_dem - p.vt_theory), std::fabs(p.spin_dem - p.spin_theory),
                      std::fabs(p.vn_dem - p.vn_theory)});
  const std::string csv = dir + "/oblique_impact.csv";
  write_file_atomically(csv, oblique_csv(points));
  const std::string theory = dir + "/oblique_impact_theory.csv";
  write_file_atomically(theory, oblique_theory_csv(s, 12, 240));
  const std::string gp = dir + "/oblique_impact.gp";
  write_file_atomically(
      gp,
      "# gnuplot " + gp + "  (written by silo verify " + file + ")\n"
      "set terminal pngcairo size 900,600 font ',11'\nset output '" + dir + "/oblique_impact.png'\n"
      "set datafile separator ','\nset key top left\nset grid\n"
      "set xlabel 'incoming slip at the contact point / normal speed, u_{t0} / v_n  (0 to 89 degrees of incidence)'\n"
      "set ylabel 'change on rebound / v_n'\nset xrange [0:12]\n"
      "set title \"Oblique disc-wall impact: silo-dem (" + backend + ") against the analytic reference\\n"
      "dashpot-limited at small incidence, sliding (impulse = mu x integral |F_n|) at large\"\n"
      "plot '" + theory + "' skip 1 using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'tangential velocity, theory', \\\n"
      "     '" + csv + "' skip 1 using 2:($3-$2) with points pt 7 ps 1.2 lc rgb '#1f77b4' title 'tangential velocity, DEM', \\\n"
      "     '" + theory + "' skip 1 using 1:3 with lines lw 2 lc rgb '#d62728' title 'spin R omega, theory', \\\n"
      "     '" + csv + "' skip 1 using 2:5 with points pt 5 ps 1.2 lc rgb '#d62728' title 'spin R omega, DEM'\n");
  console::out("oblique impact, %zu angles from 0 to 89 degrees: largest |DEM - theory| = %.3g v_n\n", points.size(), worst);
  console::out("table: %s\n", csv.c_str());
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    if (std::system(("gnuplot '" + gp + "'").c_str()) != 0) throw std::runtime_error("gnuplot failed on " + gp);
    console::out("figure: %s/oblique_impact.png\n", dir.c_str());
  } else {
    console::out("figure: install gnuplot (apt-get install gnuplot-nox), then run: gnuplot %s\n", gp.c_str());
  }
  return 0;
}

}  // namespace silo::cli
