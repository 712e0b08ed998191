#include "src/verify/accuracy_study.h"
#include "src/core/console.h"
#include "src/core/number_text.h"
#include "src/sim/backends.h"

#include <algorithm>
#include <array>
#include <tuple>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <sys/resource.h>

#include "src/core/backend.h"
#include "src/sim/member_run.h"
#include "src/analysis/paper_fits.h"

namespace silo {
namespace {


std::string short_num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

double cpu_seconds_now() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Sampling at the same physical interval whatever the step.
std::string sample_every_for(const Scenario& base, double dt) {
  const double every = static_cast<double>(base.time.sample_every) * base.time.dt / dt;
  return "time.sample_every=" + std::to_string(std::max(1L, std::lround(every)));
}

bool wanted(const std::vector<std::string>& groups, const std::string& g) {
  if (groups.empty()) return true;
  for (const auto& x : groups)
    if (g.rfind(x, 0) == 0) return true;
  return false;
}

ConfigResult config_of(const Scenario& s, const std::string& label, const EnsembleResult& e) {
  ConfigResult c;
  c.label = label;
  c.W = s.silo.width, c.D = s.silo.outlet.width, c.e = s.silo.outlet.center, c.s = s.silo.outlet.gap_to_right_wall;
  c.gravity = s.gravity, c.diameter = s.grains.diameter;
  c.profile = ensemble_profile(s, e);
  c.rate = discharge_rate(e);
  return c;
}

// The measurements of one ensemble (no comparison yet).
AccuracyPoint measure(const Scenario& s, const std::string& backend, const EnsembleResult& e, const ConfigResult& c) {
  AccuracyPoint p;
  p.backend = backend;
  p.dt = s.time.dt, p.stiffness = s.contact.stiffness;
  p.members = static_cast<int>(e.members.size());
  for (const auto& m : e.members) p.particle_steps += static_cast<double>(m.computed_steps()) * s.grains.count;
  p.rate = c.rate.mean, p.rate_stderr = c.rate.stderr_;
  double se = 0;
  int bins = 0;
  for (const auto& row : c.profile)
    if (std::fabs(row.xhat) <= 1 && row.samples > 0) se += row.vy_stderr, ++bins;
  p.profile_stderr = bins ? se / bins : NAN;
  const bool centric = s.silo.outlet.center == 0;
  const FitResult f = centric ? fit_eq7({&c}) : fit_eq8({&c}, c.label);
  p.fit_status = f.status;
  if (f.converged) {
    p.p1 = f.value[0], p.p1_err = f.error[0];
    const std::size_t k = centric ? 2 : 3;  // nu of Eq. 7; mu of Eq. 8
    p.p2 = f.value[k], p.p2_err = f.error[k];
  } else {
    p.p1 = p.p2 = p.p1_err = p.p2_err = NAN;
  }
  return p;
}

// The profile's difference from the reference over the outlet's bins.
void compare(AccuracyPoint& p, const ConfigResult& c, const ConfigResult& ref) {
  double z2 = 0, a2 = 0, pz2 = 0, pa2 = 0;
  int n = 0;
  for (std::size_t k = 0; k < c.profile.size() && k < ref.profile.size(); ++k) {
    const ProfileRow &a = c.profile[k], &b = ref.profile[k];
    if (std::fabs(b.xhat) > 1 || a.samples == 0 || b.samples == 0) continue;
    const double dv = a.vy - b.vy, sv = std::hypot(a.vy_stderr, b.vy_stderr);
    const double dp = a.phi - b.phi, sp = std::hypot(a.phi_stderr, b.phi_stderr);
    a2 += dv * dv, pa2 += dp * dp;
    z2 += sv > 0 ? dv * dv / (sv * sv) : 0;
    pz2 += sp > 0 ? dp * dp / (sp * sp) : 0;
    ++n;
  }
  p.profile_rms_z = n ? std::sqrt(z2 / n) : NAN, p.profile_rms_abs = n ? std::sqrt(a2 / n) : NAN;
  p.phi_rms_z = n ? std::sqrt(pz2 / n) : NAN, p.phi_rms_abs = n ? std::sqrt(pa2 / n) : NAN;
}

// The first m members, each cut to its first k time blocks: what a cheaper averaging would have
// measured (the same seeds and steps).
EnsembleResult subset(const EnsembleResult& e, int m, int k) {
  EnsembleResult out;
  for (int i = 0; i < m && i < static_cast<int>(e.members.size()); ++i) {
    MemberResult r = e.members[static_cast<std::size_t>(i)];
    r.blocks.resize(static_cast<std::size_t>(k));
    r.sampling_steps = r.sampling_steps * k / kTimeBlocks;
    out.members.push_back(std::move(r));
  }
  return out;
}

}  // namespace

nlohmann::json AccuracyPoint::to_json() const {
  auto f = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"group", group},         {"label", label},
          {"backend", backend},     {"dt", dt},
          {"stiffness", stiffness}, {"members", members},
          {"sampled_fraction", sampled_fraction},
          {"wall_seconds", wall_seconds}, {"cpu_seconds", cpu_seconds},
          {"particle_steps", particle_steps},
          {"discharge_rate", f(rate)}, {"discharge_rate_stderr", f(rate_stderr)},
          {"profile_vy_rms_difference_in_stderr", f(profile_rms_z)}, {"profile_vy_rms_difference", f(profile_rms_abs)},
          {"profile_phi_rms_difference_in_stderr", f(phi_rms_z)}, {"profile_phi_rms_difference", f(phi_rms_abs)},
          {"profile_vy_mean_stderr", f(profile_stderr)},
          {"fit_status", fit_status},
          {"fit_p1", f(p1)}, {"fit_p1_error", f(p1_err)}, {"fit_p2", f(p2)}, {"fit_p2_error", f(p2_err)}};
}

StudyPlan accuracy_plan(const std::string& file, const std::vector<std::string>& sets, const std::vector<std::string>& groups) {
  const Scenario base = load_scenario(file, sets);
  if (base.scene.given) throw ScenarioError(file + ": silo study accuracy studies a silo; this is an explicit scene");
  StudyPlan plan;
  const double dt0 = base.time.dt, k0 = base.contact.stiffness;
  // True when the loader accepts the variant; otherwise it is named with the loader's reason.
  auto add = [&](const std::string& group, const std::string& label, const std::string& backend, std::vector<std::string> extra) {
    std::vector<std::string> all = sets;
    all.insert(all.end(), extra.begin(), extra.end());
    try {
      load_scenario(file, all, solver_of(backend));
    } catch (const ScenarioError& e) {
      plan.refused.push_back(label + ": " + e.what());
      return false;
    }
    plan.variants.push_back({group, label, backend, std::move(extra)});
    return true;
  };
  auto with_dt = [&](double dt) { return std::vector<std::string>{"time.dt=" + round_trip_text(dt), sample_every_for(base, dt)}; };
  if (!add("reference", "reference: dt / 4", "native", with_dt(dt0 / 4)))
    throw ScenarioError(file + ": the reference (dt / 4) is refused: " + plan.refused.back());
  // Whether the reference is converged: half its step must agree with it within the errors.
  add("reference", "reference check: dt / 8", "native", with_dt(dt0 / 8));
  if (wanted(groups, "time"))
    for (double f : {0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0})
      if (!add("time step", "dt x " + short_num(f), "native", with_dt(dt0 * f))) break;  // the stability bound
  if (wanted(groups, "stiffness"))
    for (double k : {1e5, 1e6, 1e7}) {
      if (k == k0) continue;  // that is "dt x 1"
      const double dt = dt0 * std::sqrt(k0 / k);
      std::vector<std::string> extra = with_dt(dt);
      extra.push_back("contact.stiffness=" + exact_text(k));
      add("stiffness", "k_n " + short_num(k) + ", dt " + short_num(dt), "native", extra);
    }
  if (wanted(groups, "backend")) {
    add("backend", "box2d, dt x 1", "box2d", with_dt(dt0));
    const double rigid_dt = 1.0 / 150;
    add("backend", "box2d_rigid, dt 1/150", "box2d_rigid", with_dt(rigid_dt));
  }
  return plan;
}

StudyResult run_accuracy_study(const std::string& file, const std::vector<std::string>& sets, const StudyPlan& plan,
                               const StudyOptions& o) {
  StudyResult out;
  out.refused = plan.refused;
  const Scenario base = load_scenario(file, sets);
  const bool centric = base.silo.outlet.center == 0;
  out.p1_name = centric ? "alpha1" : "alpha", out.p2_name = centric ? "nu" : "mu";
  ConfigResult ref_config;
  EnsembleResult ref_ensemble;
  Scenario ref_scenario;
  for (const AccuracyVariant& v : plan.variants) {
    std::vector<std::string> all = sets;
    all.insert(all.end(), v.sets.begin(), v.sets.end());
    const Scenario s = load_scenario(file, all, solver_of(v.backend));
    if (o.verbose) console::progress("study: %s (%s, dt %g, k_n %g)\n", v.label.c_str(), v.backend.c_str(), s.time.dt, s.contact.stiffness);
    EnsembleOptions eo;
    eo.threads = o.threads;
    const double cpu0 = cpu_seconds_now();
    const EnsembleResult e = run_ensemble(s, v.backend, eo);
    const double cpu = cpu_seconds_now() - cpu0;
    if (static_cast<int>(e.members.size()) != s.ensemble.members) throw std::runtime_error(v.label + ": not every member finished");
    const ConfigResult c = config_of(s, v.label, e);
    AccuracyPoint p = measure(s, v.backend, e, c);
    p.group = v.group, p.label = v.label;
    p.wall_seconds = e.wall_seconds, p.cpu_seconds = cpu;
    if (out.points.empty()) ref_config = c, ref_ensemble = e, ref_scenario = s;
    compare(p, c, ref_config);
    out.points.push_back(p);
  }
  // Averaging effort, from the reference's own members: fewer members, a shorter window.
  const AccuracyPoint& ref = out.points.front();
  const int members = ref.members;
  for (int m = 1; m <= members; m = m < members && 2 * m > members ? members : 2 * m) {
    for (int k : {kTimeBlocks / 4, kTimeBlocks / 2, kTimeBlocks}) {
      if (m == 1 && k < 4) continue;  // a single member's error needs its time blocks
      const EnsembleResult sub = subset(ref_ensemble, m, k);
      const ConfigResult c = config_of(ref_scenario, "effort", sub);
      AccuracyPoint p = measure(ref_scenario, ref.backend, sub, c);
      p.group = "averaging";
      p.sampled_fraction = static_cast<double>(k) / kTimeBlocks;
      p.label = std::to_string(m) + (m == 1 ? " member" : " members") + " x " + short_num(p.sampled_fraction) + " window" +
                (m == 1 ? " (time blocks)" : "");
      // Cost at the reference's speed: its CPU seconds per particle-step.
      p.cpu_seconds = ref.cpu_seconds * p.particle_steps / ref.particle_steps;
      p.wall_seconds = NAN;
      p.profile_rms_z = p.profile_rms_abs = p.phi_rms_z = p.phi_rms_abs = NAN;  // a part of the reference itself
      out.effort.push_back(p);
    }
    if (m == members) break;
  }
  return out;
}

std::string accuracy_csv(const StudyResult& r) {
  std::ostringstream o;
  o << "group,label,backend,dt,stiffness,members,sampled_fraction,wall_seconds,cpu_seconds,particle_steps,discharge_rate,"
       "discharge_rate_stderr,vy_rms_diff_stderr,vy_rms_diff,phi_rms_diff_stderr,phi_rms_diff,vy_mean_stderr,"
    << r.p1_name << "," << r.p1_name << "_err," << r.p2_name << "," << r.p2_name << "_err\n";
  auto row = [&](const AccuracyPoint& p) {
    o << p.group << ",\"" << p.label << "\"," << p.backend << "," << exact_text(p.dt) << "," << exact_text(p.stiffness) << "," << p.members << ","
      << p.sampled_fraction << "," << p.wall_seconds << "," << p.cpu_seconds << "," << p.particle_steps << "," << p.rate << ","
      << p.rate_stderr << "," << p.profile_rms_z << "," << p.profile_rms_abs << "," << p.phi_rms_z << "," << p.phi_rms_abs << ","
      << p.profile_stderr << "," << p.p1 << "," << p.p1_err << "," << p.p2 << "," << p.p2_err << "\n";
  };
  for (const auto& p : r.points) row(p);
  for (const auto& p : r.effort) row(p);
  return o.str();
}

std::string accuracy_markdown(const StudyResult& r) {
  std::ostringstream o;
  const AccuracyPoint& ref = r.points.front();
  char b[512];
  auto diff = [](double v, double v_ref, double e, double e_ref) {
    char s[64];
    if (!std::isfinite(v) || !std::isfinite(v_ref)) return std::string("-");
    std::snprintf(s, sizeof s, "%+.3f (%.1f se)", v - v_ref, std::fabs(v - v_ref) / std::hypot(e, e_ref));
    return std::string(s);
  };
  o << "| variant | CPU s | wall s | v_y rms diff (se) | phi rms diff (se) | Q | dQ | " << r.p1_name << " | d" << r.p1_name << " | "
    << r.p2_name << " | d" << r.p2_name << " |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : r.points) {
    std::snprintf(b, sizeof b, "| %s | %.0f | %.0f | %.3f (%.2f) | %.4f (%.2f) | %.2f +- %.2f | %s | %.3f +- %.3f | %s | %.3f +- %.3f | %s |\n",
                  p.label.c_str(), p.cpu_seconds, p.wall_seconds, p.profile_rms_abs, p.profile_rms_z, p.phi_rms_abs, p.phi_rms_z,
                  p.rate, p.rate_stderr, &p == &ref ? "" : diff(p.rate, ref.rate, p.rate_stderr, ref.rate_stderr).c_str(), p.p1,
                  p.p1_err, &p == &ref ? "" : diff(p.p1, ref.p1, p.p1_err, ref.p1_err).c_str(), p.p2, p.p2_err,
                  &p == &ref ? "" : diff(p.p2, ref.p2, p.p2_err, ref.p2_err).c_str());
    o << b;
  }
  o << "\n| averaging effort (from the reference's members) | CPU s | mean stderr of v_y | Q | " << r.p1_name << " | " << r.p2_name
    << " |\n|---|---|---|---|---|---|\n";
  for (const auto& p : r.effort) {
    std::snprintf(b, sizeof b, "| %s | %.0f | %.3f | %.2f +- %.2f | %.3f +- %.3f | %.3f +- %.3f |\n", p.label.c_str(), p.cpu_seconds,
                  p.profile_stderr, p.rate, p.rate_stderr, p.p1, p.p1_err, p.p2, p.p2_err);
    o << b;
  }
  // What the data resolve: differences from the reference of at least 3 combined standard
  // errors; everything else is within the noise of this many members.
  o << "\nResolved (|difference| >= 3 combined standard errors):\n";
  int resolved = 0;
  for (std::size_t k = 1; k < r.points.size(); ++k) {
    const AccuracyPoint& p = r.points[k];
    const std::array<std::tuple<const char*, double, double, double, double>, 3> q = {
        std::tuple{"Q", p.rate, ref.rate, p.rate_stderr, ref.rate_stderr},
        std::tuple{r.p1_name.c_str(), p.p1, ref.p1, p.p1_err, ref.p1_err},
        std::tuple{r.p2_name.c_str(), p.p2, ref.p2, p.p2_err, ref.p2_err}};
    for (const auto& [name, v, vr, e, er] : q) {
      const double z = std::fabs(v - vr) / std::hypot(e, er);
      if (!(z >= 3)) continue;
      std::snprintf(b, sizeof b, "- %s: %s %+.3g (%.1f se)\n", p.label.c_str(), name, v - vr, z);
      o << b, ++resolved;
    }
  }
  if (resolved == 0) o << "- nothing: every variant agrees with the reference within 3 standard errors\n";
  if (r.points.size() > 1 && r.points[1].label.rfind("reference check", 0) == 0) {
    const AccuracyPoint& c = r.points[1];
    const double z = std::max({std::fabs(c.rate - ref.rate) / std::hypot(c.rate_stderr, ref.rate_stderr),
                               std::fabs(c.p1 - ref.p1) / std::hypot(c.p1_err, ref.p1_err),
                               std::fabs(c.p2 - ref.p2) / std::hypot(c.p2_err, ref.p2_err)});
    std::snprintf(b, sizeof b, "\nThe reference at half its step (dt / 8) differs by at most %.1f standard errors: %s.\n", z,
                  z < 2 ? "converged within the errors" : z < 3 ? "converged at 3 standard errors, not at 2" : "NOT converged");
    o << b;
  }
  // The practical answer the data support: the longest step none of whose differences is
  // resolved, its cost against the scenario's own step, and the bias it leaves unresolved.
  const AccuracyPoint* nominal = nullptr;
  const AccuracyPoint* longest = nullptr;
  double bound = 0;
  for (const auto& p : r.points) {
    if (p.group != "time step") continue;
    if (p.label == "dt x 1") nominal = &p;
    const double zq = std::fabs(p.rate - ref.rate) / std::hypot(p.rate_stderr, ref.rate_stderr);
    const double z1 = std::fabs(p.p1 - ref.p1) / std::hypot(p.p1_err, ref.p1_err);
    const double z2 = std::fabs(p.p2 - ref.p2) / std::hypot(p.p2_err, ref.p2_err);
    if (zq < 3 && z1 < 3 && z2 < 3 && (!longest || p.dt > longest->dt))
      longest = &p, bound = std::fabs(p.rate - ref.rate) + 3 * std::hypot(p.rate_stderr, ref.rate_stderr);
  }
  if (longest && nominal) {
    std::snprintf(b, sizeof b,
                  "\nThe longest step none of whose differences is resolved: %s (dt = %.3g), %.0f CPU s against %.0f at dt x 1 "
                  "(%.1fx less). At this noise that bounds its bias in Q by %.2f grains per unit time (%.1f%%, 3 standard "
                  "errors); more members would bound it tighter.\n",
                  longest->label.c_str(), longest->dt, longest->cpu_seconds, nominal->cpu_seconds,
                  nominal->cpu_seconds / std::max(longest->cpu_seconds, 1e-9), bound, 100 * bound / ref.rate);
    o << b;
  }
  if (!r.refused.empty()) {
    o << "\nRefused by the stability rule or the loader:\n";
    for (const auto& x : r.refused) o << "- " << x << "\n";
  }
  return o.str();
}

std::string accuracy_plot_data(const StudyResult& r) {
  std::ostringstream o;
  const AccuracyPoint& ref = r.points.front();
  // Blocks 0-2: |difference| and combined standard error per variant, for Q, p1, p2.
  const std::array<double AccuracyPoint::*, 3> value = {&AccuracyPoint::rate, &AccuracyPoint::p1, &AccuracyPoint::p2};
  const std::array<double AccuracyPoint::*, 3> error = {&AccuracyPoint::rate_stderr, &AccuracyPoint::p1_err, &AccuracyPoint::p2_err};
  // Within a block, one line per knob: the points of a group in order, a blank line between groups.
  for (std::size_t q = 0; q < 3; ++q) {
    o << "# cpu_seconds |difference| combined_stderr \"label\" knob (1 reference check, 2 time step, 3 stiffness, 4 backend)\n";
    std::string group;
    int knob = 0;
    for (std::size_t k = 1; k < r.points.size(); ++k) {
      const AccuracyPoint& p = r.points[k];
      if (p.group != group) {
        if (k > 1) o << "\n";
        group = p.group, ++knob;
      }
      o << p.cpu_seconds << " " << std::fabs(p.*value[q] - ref.*value[q]) << " " << std::hypot(p.*error[q], ref.*error[q]) << " \""
        << p.label << "\" " << knob << "\n";
    }
    o << "\n\n";
  }
  // Block 3: the averaging effort, standard error of Q against CPU seconds.
  o << "# cpu_seconds stderr_Q \"label\"\n";
  for (std::size_t k = 0; k < r.effort.size(); ++k) {
    const AccuracyPoint& p = r.effort[k];
    if (k > 0 && p.members != r.effort[k - 1].members) o << "\n";  // a line per member count
    o << p.cpu_seconds << " " << p.rate_stderr << " \"" << p.label << "\" " << p.members << "\n";
  }
  // Blocks 4-6: the averaging knob on the error panels, for Q, p1, p2: what members x window buys,
  // its standard error against its cost; the Pareto front only (each point smaller than every
  // cheaper one), since a single subset's error estimate is itself noisy.
  std::vector<const AccuracyPoint*> by_cost;
  for (const auto& p : r.effort) by_cost.push_back(&p);
  std::sort(by_cost.begin(), by_cost.end(), [](const AccuracyPoint* a, const AccuracyPoint* b) { return a->cpu_seconds < b->cpu_seconds; });
  for (std::size_t q = 0; q < 3; ++q) {
    o << "\n\n# cpu_seconds stderr \"label\" (members x window)\n";
    double best = INFINITY;
    for (const AccuracyPoint* p : by_cost)
      if (p->*error[q] < best) {
        best = p->*error[q];
        o << p->cpu_seconds << " " << best << " \"" << p->label << "\"\n";
      }
  }
  return o.str();
}

std::string accuracy_plot_script(const StudyResult& r, const std::string& data_file) {
  std::ostringstream o;
  o << "# silo study accuracy: differences from the reference (dt / 4) against cost, a line per knob;\n"
    << "# bars: the combined standard error; dashed grey: members x window, the standard error that\n"
    << "# averaging effort leaves (its Pareto front)\n"
    << "set termoption noenhanced\n"  // labels such as box2d_rigid stay as written
    << "set multiplot layout 2,2\nset logscale x\nset xlabel 'CPU seconds'\nset key off\nset grid\n";
  const std::string names[3] = {"|Q - Q_ref| (grains per unit time)", "|" + r.p1_name + " - ref|", "|" + r.p2_name + " - ref|"};
  for (int q = 0; q < 3; ++q)
    o << "set title '" << names[q] << "'\n"
      << "plot '" << data_file << "' index " << q << " using 1:2:3:5 with yerrorlines pt 7 lc variable, '' index " << q
      << " using 1:2:4 with labels offset 0,1 font ',7', '' index " << 4 + q
      << " using 1:2 with linespoints dt 2 pt 6 lc rgb 'gray40'\n";
  o << "set title 'averaging effort: standard error of Q'\nset logscale y\n"
    << "plot '" << data_file << "' index 3 using 1:2:4 with linespoints pt 7 lc variable, '' index 3 using 1:2:3 with labels offset 0,1 font ',7'\n"
    << "unset multiplot\n";
  return o.str();
}

}  // namespace silo
