#pragma once
// silo study accuracy: what each digit of accuracy costs (issue: performance).
//
// One scenario is run as a set of variants against a fine reference (dt / 4, the native backend),
// each an ensemble of the same members (same seeds, same physical times):
//  - time step: dt x {1/2, 1, 2, 4, 8, ...} up to the first one the stability rule refuses;
//  - stiffness: k_n = 1e5, 1e6, 1e7 with dt scaled as 1/sqrt(k_n), the same steps per contact;
//  - backend: box2d at dt, and Box2D's rigid solver at its own step (1/150);
// and the reference's own members give the averaging effort: m members x a fraction of the
// sampling window, down to one member whose error comes from blocks of its time series.
// For each: wall and CPU seconds, particle-steps, the outlet profile's difference from the
// reference (rms over the outlet's bins, in combined standard errors and absolute), the fitted
// alpha1 and nu (Eq. 7; Eq. 8's alpha and mu off centre) and the discharge rate, each with its
// difference from the reference.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/sim/ensemble.h"
#include "src/sim/results.h"
#include "src/sim/scenario.h"

namespace silo {

struct AccuracyVariant {
  std::string group;   // "reference", "time step", "stiffness", "backend"
  std::string label;   // e.g. "dt x 2"
  std::string backend;
  std::vector<std::string> sets;  // overrides on top of the scenario's
};

// The variants of a scenario file (with the user's overrides), the reference first; variants the
// scenario loader refuses (an unstable step) are left out and named in `refused`.
struct StudyPlan {
  std::vector<AccuracyVariant> variants;
  std::vector<std::string> refused;  // "dt x 16: <the loader's reason>"
};
StudyPlan accuracy_plan(const std::string& file, const std::vector<std::string>& sets, const std::vector<std::string>& groups);

// What one run measured, and its differences from the reference.
struct AccuracyPoint {
  std::string group, label, backend;
  double dt = 0, stiffness = 0;
  int members = 0;
  double sampled_fraction = 1;  // of the sampling window (averaging effort)
  double wall_seconds = 0, cpu_seconds = 0, particle_steps = 0;
  double rate = 0, rate_stderr = 0;                  // discharge rate
  double profile_rms_z = 0, profile_rms_abs = 0;     // v_y over the outlet: in combined stderr, in sqrt(g d)
  double phi_rms_z = 0, phi_rms_abs = 0;             // solid fraction over the outlet
  double profile_stderr = 0;                         // mean standard error of v_y over the outlet's bins
  std::string fit_status;
  double p1 = 0, p1_err = 0, p2 = 0, p2_err = 0;     // alpha1, nu (centric) or alpha, mu (off centre)
  nlohmann::json to_json() const;
};

struct StudyOptions {
  int threads = 1;
  bool verbose = false;
};

// Runs every variant and the averaging-effort subsets; the reference is points[0].
struct StudyResult {
  std::vector<AccuracyPoint> points;  // reference, variants
  std::vector<AccuracyPoint> effort;  // subsets of the reference ensemble
  std::vector<std::string> refused;
  std::string p1_name, p2_name;
};
StudyResult run_accuracy_study(const std::string& file, const std::vector<std::string>& sets, const StudyPlan& plan,
                               const StudyOptions& options);

// The study as CSV (one row per point, both tables) and as a Markdown table.
std::string accuracy_csv(const StudyResult& r);
std::string accuracy_markdown(const StudyResult& r);

// The figure: the differences from the reference in Q, p1 and p2 (with the combined standard
// error as bars) against CPU seconds, one point per variant, and the averaging effort's standard
// errors; data (gnuplot's format, one block per panel) and the script that reads `data_file`.
std::string accuracy_plot_data(const StudyResult& r);
std::string accuracy_plot_script(const StudyResult& r, const std::string& data_file);

}  // namespace silo
