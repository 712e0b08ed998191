#include "src/analysis/analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "src/analysis/collapse.h"
#include "src/analysis/member_profile.h"
#include "src/core/csv_numbers.h"
#include "src/core/number_text.h"
#include "src/sim/scenario.h"
#include "version.h"

namespace silo {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<ProfileRow> read_profile_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  std::getline(in, line);  // header: x,xhat,vy,vy_stderr,phi,phi_stderr,samples[,vy_pooled,vy_pooled_stderr]
  if (line.rfind("x,xhat,vy,vy_stderr,phi,phi_stderr,samples", 0) != 0)
    throw std::runtime_error(path + ": not a silo-dem profile (header '" + line + "')");
  // Older files lack the pooled (9 columns) or the member-only errors (11).
  const int columns = line.find(",vy_member_stderr,phi_member_stderr") != std::string::npos ? 11
                      : line.find(",vy_pooled,vy_pooled_stderr") != std::string::npos   ? 9
                                                                                         : 7;
  std::vector<ProfileRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    double v[11] = {0, 0, 0, 0, 0, 0, 0, NAN, NAN, NAN, NAN};
    if (!read_csv_numbers(line, v, columns)) throw std::runtime_error(path + ": unreadable row '" + line + "'");
    rows.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10]});
  }
  return rows;
}

std::string key_of(char by, double v) {
  std::ostringstream o;
  o << by << "=" << v;
  return o.str();
}

// The families' configurations, by e or s value, sorted.
std::map<double, std::vector<const ConfigResult*>> family(const std::vector<FamilyMember>& m, char by) {
  std::map<double, std::vector<const ConfigResult*>> f;
  for (const auto& x : m)
    if (x.by == by) f[x.value].push_back(&x.result);
  return f;
}

Curve curve_of(const ScaledPoints& p) {
  Curve c{p.x, p.y, p.sigma};
  std::vector<std::size_t> order(c.x.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return c.x[a] < c.x[b]; });
  Curve sorted;
  for (std::size_t i : order) sorted.x.push_back(c.x[i]), sorted.y.push_back(c.y[i]), sorted.sigma.push_back(c.sigma[i]);
  return sorted;
}

json parameter(double value, double error) {
  return {{"value", std::isfinite(value) ? json(value) : json(nullptr)}, {"error", std::isfinite(error) ? json(error) : json(nullptr)}};
}

// A fit of y(s) on the per-s values of one parameter of the per-s fits.
FitResult fit_of_s(const std::string& name, std::vector<std::string> params, std::vector<double> start, Model m,
                   const std::vector<double>& s, const std::vector<double>& y, const std::vector<double>& err,
                   const Conventions& conv) {
  FitProblem f{name, params, std::move(start), std::move(m), s, y, floored_sigmas(err)};
  f.covariance = conv.shrink_covariance ? CovarianceScaling::by_chi2 : CovarianceScaling::up_only;
  f.reference = published(params);
  return fit(f);
}

double number(const json& v) { return v.is_number() ? v.get<double>() : NAN; }
json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

double threshold_of(int dof) { return dof > 0 ? 1 + 3 * std::sqrt(2.0 / dof) : NAN; }

}  // namespace

ConfigResult read_config_result_or_throw(const std::string& folder, const std::string& label, const Conventions& conv);

json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": not valid JSON (" + e.what() + ")");
  }
}

ConfigResult read_config_result(const std::string& folder, const std::string& label, const Conventions& conv) {
  try {
    return read_config_result_or_throw(folder, label, conv);
  } catch (const json::exception&) {
    // A summary another program wrote, or of a run that produced no result: say which file.
    throw std::runtime_error(folder + "/summary.json: a value silo analyze needs is missing or not a number (the scenario's "
                             "outlet, gravity, time step, grain diameter or the discharge rate); is it a finished silo run?");
  }
}

ConfigResult read_config_result_or_throw(const std::string& folder, const std::string& label, const Conventions& conv) {
  const json summary = read_json_file(folder + "/summary.json");
  ConfigResult c;
  c.label = label;
  const json& sc = summary.at("scenario");
  c.W = sc.at("silo").at("width").get<double>();
  c.D = sc.at("silo").at("outlet").at("width").get<double>();
  c.e = sc.at("silo").at("outlet").at("center").get<double>();
  c.s = sc.at("silo").at("outlet").at("gap_to_right_wall").get<double>();
  c.gravity = sc.at("gravity").get<double>();
  c.dt = sc.at("time").at("dt").get<double>();
  c.diameter = sc.at("grains").at("diameter").get<double>();
  c.grains = sc.at("grains").value("count", 0);
  {
    const json& k = sc.at("contact");
    c.papers_law = c.W == 40 && c.diameter == 1 && sc.at("grains").value("polydispersity", 0.0) == 0.1 &&
                   k.value("stiffness", 0.0) == 1e6 && k.value("restitution", 0.0) == 0.9 && k.value("friction", 0.0) == 0.4 &&
                   k.value("tangential_damping_ratio", 0.0) == 1 && c.gravity == 1 && c.dt == 1e-4 &&
                   fingerprint_form(sc).value("silo", json::object()).value("base", json::object()).empty();
  }
  if (const json hopper = sc.at("silo").value("hopper", json::object()); hopper.value("angle", json()).is_number())
    c.hopper_angle = hopper["angle"].get<double>() < 90 ? hopper["angle"].get<double>() : 0;  // 90: the flat base
  c.rate.mean = number(summary.at("discharge_rate").at("value"));  // null: nothing flowed (a jam)
  c.rate.stderr_ = number(summary.at("discharge_rate").value("stderr", json()));
  c.profile = read_profile_csv(folder + "/profile.csv");
  c.conventions = conv;
  read_member_profile(folder, c, conv);
  return c;
}

std::vector<FamilyMember> read_results(const std::string& dir, std::vector<std::string>* missing, const Conventions& conv) {
  std::vector<FamilyMember> out;
  const std::string record = dir + "/sweep.json";
  if (!fs::exists(record)) {
    if (!fs::exists(dir + "/summary.json"))
      throw std::runtime_error(dir + ": neither a sweep (sweep.json) nor a run's results (summary.json)");
    FamilyMember m{read_config_result(dir, fs::path(dir).filename().string(), conv), 'e', 0};
    if (m.result.all_jammed)
      throw ScenarioError(dir + ": every member jammed (summary.json, per_member): there is no flowing profile to fit");
    m.value = m.result.e;
    out.push_back(m);
    return out;
  }
  const json sweep = read_json_file(record);
  for (const auto& c : sweep.at("configurations")) {
    const std::string folder = dir + "/" + c.at("folder").get<std::string>();
    if (!fs::exists(folder + "/summary.json") || !fs::exists(folder + "/profile.csv")) {
      if (missing) missing->push_back(c.at("folder").get<std::string>());
      continue;
    }
    FamilyMember m{read_config_result(folder, c.at("folder").get<std::string>(), conv), c.at("by").get<std::string>().at(0),
                   c.at("value").get<double>()};
    if (m.result.all_jammed) {
      if (missing) missing->push_back(c.at("folder").get<std::string>() + " (every member jammed)");
      continue;
    }
    out.push_back(m);
  }
  return out;
}

namespace {

// Hoppers: Eqs. (7) and (11) over the centric outlets of each hopper angle, the exponents against
// the angle (the flat base as 90 degrees, where the sweep has it).
json hopper_family(const std::vector<FamilyMember>& members) {
  std::map<double, std::vector<const ConfigResult*>> by_angle;
  for (const auto& m : members)
    if (m.by == 'e' && m.value == 0 && std::isfinite(m.result.rate.mean)) by_angle[m.result.hopper_angle].push_back(&m.result);
  json rows = json::array();
  for (const auto& [angle, centric] : by_angle) {
    const FitResult f7 = fit_eq7(centric), f11 = fit_eq11(centric);
    json widths = json::array();
    for (const ConfigResult* c : centric) widths.push_back(c->D);
    rows.push_back({{"angle", angle == 0 ? 90.0 : angle}, {"flat_base", angle == 0}, {"outlet_widths", widths},
                    {"eq7", f7.to_json()}, {"eq11", f11.to_json()}});
  }
  return rows;
}

}  // namespace

json analyze(const std::vector<FamilyMember>& all) {
  // A sweep over hopper angles: each angle's exponents, and the paper's families from the flat
  // base's configurations alone (the paper's silo has no hopper).
  const bool hoppers = std::any_of(all.begin(), all.end(), [](const FamilyMember& m) { return m.result.hopper_angle > 0; });
  std::vector<FamilyMember> members;
  for (const auto& m : all)
    if (m.result.hopper_angle == 0) members.push_back(m);
  const Conventions conv = members.empty() ? Conventions{} : members.front().result.conventions;
  bool papers_law = !members.empty(), papers_size = !members.empty();
  for (const auto& m : members) papers_law = papers_law && m.result.papers_law, papers_size = papers_size && m.result.grains == 13200;
  json out = {{"program", "silo-dem"}, {"git", kGitDescribe}, {"configurations", members.size()},
              {"papers_silo", {{"law", papers_law}, {"size", papers_size}}},
              {"conventions", conv.to_json()}, {"conventions_text", conv.describe()}};
  json per_config = json::object();
  for (const auto& m : members)
    per_config[m.result.label] = {{"errors", m.result.errors},
                                  {"phi0", {{"value", number_or_null(m.result.phi0)}, {"error", number_or_null(m.result.phi0_stderr)}}},
                                  {"autocorrelation_time", number_or_null(m.result.tau)}};
  json jams = json::array();
  for (const auto& m : members)
    for (int k : m.result.jammed) jams.push_back("configuration " + m.result.label + ", member " + std::to_string(k));
  out["jammed_members_left_out"] = jams;
  json flagged = json::array();
  int tested = 0;
  for (const auto& m : members) {
    json st = json::array();
    for (const auto& q : m.result.stationarity) {
      st.push_back(q.to_json()), ++tested;
      if (!q.stationary) flagged.push_back("configuration " + m.result.label + ", member " + std::to_string(q.member));
    }
    per_config[m.result.label]["stationarity"] = st;
  }
  out["per_configuration"] = per_config;
  if (hoppers) out["hopper"] = hopper_family(all);
  out["stationarity"] = {{"members_tested", tested}, {"not_stationary", flagged},
                         {"test", "MSER-5 steady-state start within the transient, and Geweke |z| <= 3 (first 10% of the "
                                  "window against its last 50%), for the outlet velocity and the discharge"}};
  json params = json::object(), fits = json::object();
  const auto by_e = family(members, 'e'), by_s = family(members, 's');

  // Centric outlets: Eqs. (7), (11) and the Beverloo law.
  double nu = NAN;
  if (by_e.count(0.0)) {
    const auto& centric = by_e.at(0.0);
    const FitResult f7 = fit_eq7(centric, published({"alpha1", "alpha2", "nu"}));
    fits["eq7"] = f7.to_json();
    for (const char* p : {"alpha1", "alpha2", "nu"}) params[p] = parameter(f7.at(p), f7.error_of(p));
    nu = f7.at("nu");
    // Eq. (7) for each width alone: one curve for all D assumes the scaled profiles collapse;
    // a drift of the parameters with D shows where they do not.
    json per_width = json::object();
    for (const ConfigResult* c : centric) {
      const FitResult f = fit_eq7({c}, published({"alpha1", "alpha2", "nu"}));
      char key[32];
      std::snprintf(key, sizeof key, "D=%g", c->D);
      per_width[key] = f.to_json();
    }
    fits["eq7_per_width"] = per_width;
    const FitResult f11 = fit_eq11(centric, published({"eta"}));
    fits["eq11"] = f11.to_json();
    params["eta"] = parameter(f11.at("eta"), f11.error_of("eta"));
    if (centric.size() >= 3) {
      const FitResult fb = fit_beverloo(centric);
      fits["beverloo"] = fb.to_json();
      params["beverloo_C"] = parameter(fb.at("C"), fb.error_of("C"));
      params["beverloo_k"] = parameter(fb.at("k"), fb.error_of("k"));
    }
  }

  // Eccentric outlets by s: Eqs. (8) and (12) per s, then Eqs. (9), (10), (13), (14) across s.
  std::vector<double> s_all, alpha, alpha_err, mu, mu_err, beta, beta_err, gamma, gamma_err;
  std::vector<double> s_pos, xi, xi_err, C, C_err;
  json per_s = json::object();
  for (const auto& [s, configs] : by_s) {
    const FitResult f8 = fit_eq8(configs, "Eq. (8), " + key_of('s', s), published_eq8_at(s));
    const FitResult f12 = fit_eq12(configs, "Eq. (12), " + key_of('s', s), published_eq12_at(s));
    per_s[key_of('s', s)] = {{"eq8", f8.to_json()}, {"eq12", f12.to_json()}, {"outlet_widths", configs.size()}};
    if (f8.converged) {
      s_all.push_back(s);
      alpha.push_back(f8.at("alpha")), alpha_err.push_back(f8.error_of("alpha"));
      mu.push_back(f8.at("mu")), mu_err.push_back(f8.error_of("mu"));
      beta.push_back(f8.at("beta")), beta_err.push_back(f8.error_of("beta"));
      gamma.push_back(f8.at("gamma")), gamma_err.push_back(f8.error_of("gamma"));
    }
    if (f12.converged) {
      if (s == 0) {
        params["xi_s0"] = parameter(f12.at("xi"), f12.error_of("xi"));
        params["C_s0"] = parameter(f12.at("C"), f12.error_of("C"));
      } else {
        s_pos.push_back(s);
        xi.push_back(f12.at("xi")), xi_err.push_back(f12.error_of("xi"));
        C.push_back(f12.at("C")), C_err.push_back(f12.error_of("C"));
      }
    }
  }
  fits["per_s"] = per_s;
  // The paper's beta and gamma are means over s. The error of a mean over s is the standard
  // error of the per-s values, which holds their scatter, or the propagated per-s errors where
  // those are larger (a few s only).
  auto mean_over_s = [](const std::vector<double>& v, const std::vector<double>& e) {
    const double n = static_cast<double>(v.size());
    double m = 0, var = 0, ss = 0;
    for (std::size_t i = 0; i < v.size(); ++i) m += v[i], var += e[i] * e[i];
    m /= n;
    for (double x : v) ss += (x - m) * (x - m);
    const double propagated = std::sqrt(var) / n, scatter = v.size() > 1 ? std::sqrt(ss / (n - 1) / n) : NAN;
    json p = parameter(m, std::isfinite(scatter) ? std::max(propagated, scatter) : propagated);
    p["error_propagated"] = number_or_null(propagated), p["error_from_scatter"] = number_or_null(scatter);
    return p;
  };
  if (!beta.empty()) params["beta"] = mean_over_s(beta, beta_err), params["gamma"] = mean_over_s(gamma, gamma_err);
  if (s_all.size() >= 4) {
    const FitResult f9 = fit_of_s("Eq. (9)", {"a", "b", "c"}, {0.4, 1.0, 0.05}, eq9_alpha_of_s, s_all, alpha, alpha_err, conv);
    fits["eq9"] = f9.to_json();
    for (const char* p : {"a", "b", "c"}) params[p] = parameter(f9.at(p), f9.error_of(p));
  }
  if (s_all.size() >= 3 && std::isfinite(nu)) {
    const FitResult f10 = fit_eq10(s_all, mu, mu_err, nu, conv, published({"A", "B"}));
    fits["eq10"] = f10.to_json();
    for (const char* p : {"A", "B"}) params[p] = parameter(f10.at(p), f10.error_of(p));
    // B depends on the nu held fixed: with the paper's.
    fits["eq10_published_nu"] = fit_eq10(s_all, mu, mu_err, published({"nu"})[0], conv).to_json();
  }
  // How mu(s) and xi(s) run with s away from the wall: straight lines, mu over s >= 2 and xi
  // over s >= 3 (s = 1, 2 set the exclusion of the published xi decrease), and the published
  // Eq. (14) on those xi points.
  auto trend = [&](const char* name, const std::vector<double>& s, const std::vector<double>& y, const std::vector<double>& e,
                   double from) {
    std::vector<double> ss, yy, ee;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (s[i] >= from) ss.push_back(s[i]), yy.push_back(y[i]), ee.push_back(e[i]);
    if (ss.size() < 3) return json(nullptr);
    FitProblem f{name, {"intercept", "slope"}, {yy.front(), 0}, [](const std::vector<double>& p, double x) { return p[0] + p[1] * x; },
                 ss, yy, floored_sigmas(ee)};
    f.covariance = conv.shrink_covariance ? CovarianceScaling::by_chi2 : CovarianceScaling::up_only;
    json j = fit(f).to_json();
    j["from_s"] = from;
    return j;
  };
  json trends = json::object();
  if (!mu.empty()) trends["mu"] = trend("mu(s), s >= 2", s_all, mu, mu_err, 2);
  if (!xi.empty()) {
    trends["xi"] = trend("xi(s), s >= 3", s_pos, xi, xi_err, 3);
    const auto pub = published({"c2", "d2", "lambda2"});
    double chi2 = 0;
    int n = 0;
    const auto sig = floored_sigmas(xi_err);
    for (std::size_t i = 0; i < s_pos.size(); ++i)
      if (s_pos[i] >= 3) chi2 += std::pow((xi[i] - power_law_decrease(pub, s_pos[i])) / sig[i], 2), ++n;
    if (!trends["xi"].is_null()) trends["xi"]["published_eq14_chi2"] = chi2, trends["xi"]["published_eq14_points"] = n;
  }
  fits["trends"] = trends;
  if (s_pos.size() >= 4) {
    const FitResult f13 = fit_of_s("Eq. (13)", {"c1", "d1", "lambda1"}, {0.025, 0.0005, 1.5}, power_law_decrease, s_pos, C, C_err, conv);
    const FitResult f14 = fit_of_s("Eq. (14)", {"c2", "d2", "lambda2"}, {0.17, 0.05, 0.2}, power_law_decrease, s_pos, xi, xi_err, conv);
    fits["eq13"] = f13.to_json(), fits["eq14"] = f14.to_json();
    fits["eq13"]["lambda_profile"] = power_law_lambda_profile(s_pos, C, floored_sigmas(C_err)).to_json();
    fits["eq14"]["lambda_profile"] = power_law_lambda_profile(s_pos, xi, floored_sigmas(xi_err)).to_json();
    for (const char* p : {"c1", "d1", "lambda1"}) params[p] = parameter(f13.at(p), f13.error_of(p));
    for (const char* p : {"c2", "d2", "lambda2"}) params[p] = parameter(f14.at(p), f14.error_of(p));
  }
  // phi at +xbar against -xbar at s = 1, per outlet width: the largest difference in the
  // outlet and its error (the published C(1) > 0 makes the side towards the wall denser).
  if (by_s.count(1.0)) {
    json asym = json::object();
    for (const ConfigResult* c : by_s.at(1.0)) {
      double worst = 0, worst_err = NAN, worst_x = NAN;
      for (const auto& r : c->profile) {
        const double xb = 2 * (r.x - c->e) / c->D;
        if (!(xb > 0 && xb < 1 - 1e-9) || !in_solid_fraction_fit(*c, r)) continue;
        for (const auto& q : c->profile)
          if (std::fabs((q.x - c->e) + (r.x - c->e)) < 1e-9 && in_solid_fraction_fit(*c, q)) {
            const double d = r.phi - q.phi;
            if (std::fabs(d) > std::fabs(worst)) worst = d, worst_err = std::hypot(r.phi_stderr, q.phi_stderr), worst_x = xb;
          }
      }
      char key[32];
      std::snprintf(key, sizeof key, "D=%g", c->D);
      asym[key] = {{"largest", worst}, {"error", number_or_null(worst_err)}, {"at_xbar", number_or_null(worst_x)}};
    }
    out["asymmetry_s1"] = asym;
  }
  out["parameters"] = params;
  out["fits"] = fits;

  // The collapse metric for every e and every s with at least two outlet widths.
  json collapse = json::object();
  for (const auto& [by, fam] : {std::pair{'e', by_e}, std::pair{'s', by_s}}) {
    for (const auto& [v, configs] : fam) {
      if (configs.size() < 2) continue;
      std::vector<Curve> vel, phi;
      for (const auto* c : configs) vel.push_back(curve_of(scaled_velocity(*c))), phi.push_back(curve_of(scaled_solid_fraction(*c)));
      const CollapseScore cv = collapse_score(vel), cp = collapse_score(phi);
      collapse[key_of(by, v)] = {{"by", std::string(1, by)}, {"value", v}, {"outlet_widths", configs.size()},
                                 {"velocity", cv.to_json()}, {"solid_fraction", cp.to_json()},
                                 {"velocity_collapses", cv.chi2_per_dof < threshold_of(cv.dof)},
                                 {"solid_fraction_collapses", cp.chi2_per_dof < threshold_of(cp.dof)}};
    }
  }
  out["collapse"] = collapse;
  out["collapse_criterion"] = "chi2/dof of the scaled profiles about their common curve below 1 + 3 sqrt(2/dof)";
  return out;
}

namespace {

// The entries of an object keyed "s=3", "D=10", ... in the order of their numbers (not of the keys' text).
std::vector<std::pair<double, const json*>> by_number(const json& keyed) {
  std::vector<std::pair<double, const json*>> rows;
  for (const auto& [key, f] : keyed.items()) rows.emplace_back(std::stod(key.substr(2)), &f);
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return rows;
}

// A fit's test of the published parameters (FitResult::reference) as z, for a table cell.
std::string reference_z(const json& fit) {
  if (!fit.contains("reference")) return "-";
  const json& z = fit["reference"]["z"];
  if (z.is_null()) return "> 37";
  char t[32];
  std::snprintf(t, sizeof t, "%.1f", z.get<double>());
  return t;
}

std::string z_cell(const json& reference, const char* key) {
  if (!reference.contains(key)) return "-";
  const json& z = reference[key];
  if (z.is_null()) return "> 37";
  return digits(z.get<double>(), 2);
}

std::string chi2_cell(const json& fit) {
  char t[32];
  std::snprintf(t, sizeof t, "%.2f", number(fit["chi2_per_dof"]));
  return t;
}

// Each fit's points and errors with the published parameters in place of ours.
std::string published_curves_section(const json& F) {
  std::ostringstream r;
  r << "\n## The published curves on our data\n\n"
    << "Each fit's own points and errors, with the published parameters in place of ours: Delta chi2 = "
       "chi2(published) - chi2(ours), with the error bars as they are, and the same divided by max(1, chi2/dof) as "
       "the parameter errors are (a fit that misses its points by more than their errors does not then reject every "
       "other curve by itself); each with the two-sided z of its p-value (chi2 with a degree of freedom per parameter). "
       "Below 3 our data do not tell the published curve from ours; Eq. (10) keeps our nu, so it tests the published A "
       "and B alone.\n\n"
    << "| fit | points | chi2/dof, ours | Delta chi2 | its z | Delta chi2 / max(1, chi2/dof) | its z |\n|---|---|---|---|---|---|---|\n";
  for (const char* k : {"eq7", "eq9", "eq10", "eq11", "eq13", "eq14"}) {
    if (!F.contains(k) || !F[k].contains("reference")) continue;
    const json& f = F[k];
    r << "| " << f["fit"].get<std::string>() << " | " << f["points"].get<int>() << " | " << chi2_cell(f) << " | "
      << digits(number(f["reference"]["delta_chi2"]), 3) << " | " << z_cell(f["reference"], "z_unscaled") << " | "
      << digits(number(f["reference"]["delta_chi2_scaled"]), 3) << " | " << reference_z(f) << " |\n";
  }
  if (F.contains("per_s") && !F["per_s"].empty()) {
    r << "\nPer s, the published profile at that s (Eq. 8: alpha from Eq. 9, mu from Eq. 10, the mean beta and gamma; "
         "Eq. 12: xi and C from Eqs. 13 and 14, at s = 0 the published xi(0) and C(0)). The paper gives beta and gamma "
         "only as means over s, so at an s where ours differ from their mean this tests the mean too:\n\n"
      << "| s | outlet widths | Eq. (8) chi2/dof | published, z | Eq. (12) chi2/dof | published, z |\n|---|---|---|---|---|---|\n";
    for (const auto& [sv, f] : by_number(F["per_s"]))
      r << "| " << sv << " | " << (*f)["outlet_widths"].get<int>() << " | " << chi2_cell((*f)["eq8"]) << " | "
        << reference_z((*f)["eq8"]) << " | " << chi2_cell((*f)["eq12"]) << " | " << reference_z((*f)["eq12"]) << " |\n";
  }
  bool lambda_header = false;
  for (const char* k : {"eq13", "eq14"}) {
    if (!F.contains(k) || !F[k].contains("lambda_profile")) continue;
    const json& lp = F[k]["lambda_profile"];
    const auto chi2 = lp["chi2"].get<std::vector<double>>(), lambda = lp["lambda"].get<std::vector<double>>();
    if (chi2.empty()) continue;
    if (!lambda_header)
      r << "\nEqs. (13) and (14) with lambda held at each value from 0.05 to 10 (c and d then a linear fit): a chi2 "
           "that barely changes over lambda says the data fix neither lambda nor d. The constant is the fit with d = 0 "
           "(its error scaled up by chi2/dof when above 1).\n\n"
        << "| fit | points | chi2 over lambda 0.05 to 10 | lowest at lambda | constant | its chi2 |\n|---|---|---|---|---|---|\n";
    lambda_header = true;
    const auto lo = std::min_element(chi2.begin(), chi2.end()), hi = std::max_element(chi2.begin(), chi2.end());
    r << "| " << F[k]["fit"].get<std::string>() << " | " << lp["points"].get<int>() << " | " << digits(*lo) << " to " << digits(*hi)
      << " | " << digits(lambda[static_cast<std::size_t>(lo - chi2.begin())], 2) << " | "
      << with_error(number(lp["constant"]), lp.contains("constant_error") ? number(lp["constant_error"]) : NAN) << " | "
      << digits(number(lp["constant_chi2"])) << " |\n";
  }
  return r.str();
}

// A per-s parameter's error, and the part the sampling noise alone gives: the covariance
// part unscaled by chi2/dof (which grows it where one curve misses several widths), with
// phi0's part kept.
std::pair<double, double> error_and_noise(const json& fit, const char* p) {
  const json& q = fit["parameters"][p];
  const double e = number(q["error"]), from_phi0 = q.contains("error_from_phi0") ? number(q["error_from_phi0"]) : 0;
  const double scale = std::max(1.0, number(fit["chi2_per_dof"]));
  const double cov = std::max(0.0, e * e - from_phi0 * from_phi0);
  return {e, std::sqrt(cov / scale + from_phi0 * from_phi0)};
}

std::string precision_section(const json& F) {
  if (!F.contains("per_s") || F["per_s"].empty()) return "";
  std::ostringstream r;
  r << "\n## Precision at each s\n\n"
    << "The errors of alpha(s) (Eq. 8) and C(s) (Eq. 12), and in brackets the part the sampling noise alone gives "
       "(the covariance not scaled up by chi2/dof, phi0's part kept): where the two differ, one curve misses the "
       "widths by more than their error bars, and more sampling would not shrink the difference.\n\n"
    << "| s | outlet widths | alpha | error (noise alone) | C | error (noise alone) |\n|---|---|---|---|---|---|\n";
  for (const auto& [sv, f] : by_number(F["per_s"])) {
    const auto [ea, na] = error_and_noise((*f)["eq8"], "alpha");
    const auto [ec, nc] = error_and_noise((*f)["eq12"], "C");
    r << "| " << sv << " | " << (*f)["outlet_widths"].get<int>() << " | " << digits(number((*f)["eq8"]["parameters"]["alpha"]["value"]), 3)
      << " | " << digits(ea, 2) << " (" << digits(na, 2) << ") | " << digits(number((*f)["eq12"]["parameters"]["C"]["value"]), 2)
      << " | " << digits(ec, 2) << " (" << digits(nc, 2) << ") |\n";
  }
  return r.str();
}

std::string value_cell(double value, double error) {
  if (!std::isfinite(value)) return "-";
  return std::isfinite(error) && error > 0 ? with_error(value, error) : digits(value, 2) + ", undetermined";
}

std::string slope_text(const json& f) {
  const json& q = f["parameters"]["slope"];
  // Appended, not "literal" + string: g++ 12 warns falsely (-Wrestrict) on that form.
  std::string text = number(q["value"]) >= 0 ? "+" : "";
  text += with_error(number(q["value"]), number(q["error"]));
  text += " per unit s (chi2/dof " + digits(number(f["chi2_per_dof"]), 2) + ")";
  return text;
}

// The numbers the page's sentences about mu(s), xi(s), B and the s = 1 asymmetry rest on.
std::string trends_section(const json& fits) {
  const json& F = fits["fits"];
  std::ostringstream r;
  const bool mu = F.contains("trends") && F["trends"].contains("mu") && !F["trends"]["mu"].is_null();
  const bool xi = F.contains("trends") && F["trends"].contains("xi") && !F["trends"]["xi"].is_null();
  if (!mu && !xi && !fits.contains("asymmetry_s1")) return "";
  r << "\n## How the per-s parameters run with s\n\n";
  if (mu) r << "- mu(s), s >= 2, as a straight line: slope " << slope_text(F["trends"]["mu"]) << ".\n";
  if (F.contains("eq10_published_nu")) {
    const json& q = F["eq10_published_nu"]["parameters"];
    r << "- Eq. (10) with the paper's nu = " << published({"nu"})[0] << " held instead of ours: A = "
      << value_cell(number(q["A"]["value"]), number(q["A"]["error"])) << ", B = " << value_cell(number(q["B"]["value"]), number(q["B"]["error"]))
      << " (with ours: the parameter table).\n";
  }
  if (xi) {
    const json& x = F["trends"]["xi"];
    r << "- xi(s), s >= 3, as a straight line: slope " << slope_text(x) << "; the published Eq. (14) on these "
      << x["published_eq14_points"].get<int>() << " points: chi2 " << digits(number(x["published_eq14_chi2"])) << ".\n";
  }
  if (fits.contains("asymmetry_s1")) {
    r << "- s = 1, phi(+xbar) - phi(-xbar), the largest difference in the outlet per width:";
    for (const auto& [D, a] : by_number(fits["asymmetry_s1"]))
      r << " D = " << D << ": " << value_cell(number((*a)["largest"]), number((*a)["error"])) << " (xbar " << digits(number((*a)["at_xbar"]), 2)
        << ");";
    r << "\n";
  }
  return r.str();
}

// One rule for every verdict on the page: within 3 errors.
constexpr double kVerdictSigmas = 3;

struct Verdict {
  double value = NAN, stat = NAN, sys = NAN;
  double raw = NAN;       // |ours - published| / stat
  double outside_stat = NAN;  // outside the rounding interval, in stat
  double distance = NAN;      // outside the rounding interval, in sqrt(stat^2 + sys^2)
};

Verdict verdict_of(const json& q, const Published& pub) {
  Verdict v;
  v.value = number(q["value"]), v.stat = number(q["error"]);
  if (q.contains("systematic")) v.sys = number(q["systematic"]["value"]);
  const double total = std::hypot(v.stat, std::isfinite(v.sys) ? v.sys : 0.0);
  v.raw = std::fabs(v.value - pub.value) / v.stat;
  v.outside_stat = std::max(0.0, std::fabs(v.value - pub.value) - pub.half_unit) / v.stat;
  v.distance = std::max(0.0, std::fabs(v.value - pub.value) - pub.half_unit) / total;
  return v;
}

std::string verdict_rule_text(const json& fits) {
  const bool with_sys = fits.contains("systematic_readings");
  std::string t =
      "The published values are quoted to two or three digits without an error, so each stands for its rounding "
      "interval, the value +- half a unit of its last digit. *distance*: how far ours lies outside that interval, in our "
      "total error sqrt(stat^2 + sys^2); *outside, in stat*: the same in stat alone; *raw distance*: |ours - published| "
      "/ stat, the interval and sys ignored. stat is the fit's error; sys ";
  t += with_sys ? "the spread of our value over the readings the paper leaves open (the table below)."
                : "is not estimated here (`silo analyze --compare` estimates it), so the distance uses stat alone.";
  return t + " Within error: distance <= " + digits(kVerdictSigmas) + ", the verdict on statistics and systematics together.";
}

// The systematic spread, reading by reading.
std::string systematics_section(const json& p) {
  std::vector<std::string> readings;
  for (const auto& [name, q] : p.items())
    if (q.contains("systematic"))
      for (const auto& [reading, shift] : q["systematic"]["by_reading"].items())
        if (std::find(readings.begin(), readings.end(), reading) == readings.end()) readings.push_back(reading);
  if (readings.empty()) return "";
  std::ostringstream r;
  r << "\nThe systematic spread: for each reading the paper leaves open, the largest shift of our value when that "
       "reading alone is changed (the conventions table below), added in quadrature over the readings; beside it the "
       "statistical error.\n\n| parameter | stat |";
  for (const auto& k : readings) r << " " << k << " |";
  r << " sys |\n|---|---|";
  for (std::size_t k = 0; k < readings.size(); ++k) r << "---|";
  r << "---|\n";
  for (const auto& pub : published_values()) {
    if (!p.contains(pub.name) || !p[pub.name].contains("systematic")) continue;
    const json& q = p[pub.name];
    r << "| " << pub.name << " | " << digits(number(q["error"]), 2) << " |";
    for (const auto& k : readings) {
      const json& s = q["systematic"]["by_reading"];
      r << " " << (s.contains(k) && s[k].is_number() ? digits(s[k].get<double>(), 2) : std::string("-")) << " |";
    }
    r << " " << digits(number(q["systematic"]["value"]), 2) << " |\n";
  }
  return r.str();
}

}  // namespace

void add_systematics(json& fits, const std::vector<std::pair<ConventionVariant, json>>& variants) {
  json& params = fits.at("parameters");
  json readings = json::array();
  for (const auto& [v, f] : variants)
    if (!v.reading.empty() && std::find(readings.begin(), readings.end(), v.reading) == readings.end()) readings.push_back(v.reading);
  fits["systematic_readings"] = readings;
  for (auto& [name, q] : params.items()) {
    const double value = number(q["value"]), error = number(q["error"]);
    if (!std::isfinite(value) || !std::isfinite(error)) continue;  // undetermined: no spread to speak of
    json by = json::object();
    double sum2 = 0;
    for (const auto& [v, f] : variants) {
      if (v.reading.empty() || !f.at("parameters").contains(name)) continue;
      const double shift = std::fabs(number(f["parameters"][name]["value"]) - value);
      if (!std::isfinite(shift)) continue;
      const double before = by.contains(v.reading) ? by[v.reading].get<double>() : 0.0;
      by[v.reading] = std::max(before, shift);
    }
    for (const auto& [k, s] : by.items()) sum2 += s.get<double>() * s.get<double>();
    q["systematic"] = {{"value", std::sqrt(sum2)}, {"by_reading", by}};
  }
  // The decision on the members the stationarity test flags: how far leaving them out moves
  // each parameter, in its statistical errors.
  for (const auto& [v, f] : variants) {
    if (v.conventions.members != Conventions::Members::steady) continue;
    json moved = json::object();
    for (const auto& [name, q] : params.items()) {
      const double value = number(q["value"]), error = number(q["error"]);
      if (!std::isfinite(error) || !f.at("parameters").contains(name)) continue;
      moved[name] = std::fabs(number(f["parameters"][name]["value"]) - value) / error;
    }
    fits["without_flagged_members"] = moved;
  }
}

std::string analysis_report(const json& fits) {
  std::ostringstream r;
  r.precision(4);
  const int configurations = fits.at("configurations").get<int>();
  r << "# silo-dem analysis\n\n" << count_of(configurations, "configuration", "configurations") << "; silo-dem "
    << fits.at("git").get<std::string>() << ".\n\n";
  if (fits.contains("conventions_text"))
    r << "Conventions: " << fits["conventions_text"].get<std::string>() << " (`silo analyze --help`; `--compare` for the others).\n\n";
  const bool law = !fits.contains("papers_silo") || fits["papers_silo"].value("law", true);
  const bool size = !fits.contains("papers_silo") || fits["papers_silo"].value("size", true);
  if (fits.contains("hopper")) {
    r << "## Hoppers: the profiles' exponents against the angle\n\n"
      << "Eqs. (7) and (11) fitted over the centric outlets of each hopper angle (from the vertical; 90: the flat "
         "base). The parameters below it come from the flat base's configurations alone.\n\n"
      << "| angle | outlet widths | alpha1 | alpha2 | nu | chi2/dof of Eq. (7) | eta |\n|---|---|---|---|---|---|---|\n";
    auto cell = [&](const json& f, const char* name) {
      if (!f.value("converged", false) || !f["parameters"].contains(name)) return std::string("-");
      return value_cell(f["parameters"][name]["value"].get<double>(), f["parameters"][name]["error"].get<double>());
    };
    for (const auto& h : fits["hopper"]) {
      std::string widths;
      for (const auto& w : h["outlet_widths"]) widths += (widths.empty() ? "" : ", ") + digits(w.get<double>(), 3);
      r << "| " << digits(h["angle"].get<double>(), 3) << (h["flat_base"].get<bool>() ? " (flat)" : "") << " | " << widths
        << " | " << cell(h["eq7"], "alpha1") << " | " << cell(h["eq7"], "alpha2") << " | " << cell(h["eq7"], "nu") << " | "
        << digits(h["eq7"].value("chi2_per_dof", NAN), 3) << " | " << cell(h["eq11"], "eta") << " |\n";
    }
    r << "\n";
  }
  r << "## Parameters against the published values\n\n";
  if (!law)
    r << "**Not the paper's silo** (its width, grains, contact law, gravity or time step differ): the published values "
         "stand beside ours for orientation; the verdicts do not test the paper.\n\n";
  else if (!size)
    r << "**The paper's law, not its size** (13200 grains, H ~ 305): a shorter column changes the outlet flow by more "
         "than these errors, so the verdicts test this silo against the paper's numbers, not the reproduction.\n\n";
  r << verdict_rule_text(fits) << "\n\n"
    << "| parameter | equation | published | ours +- stat | sys | raw distance | outside, in stat | distance | within error? |\n"
    << "|---|---|---|---|---|---|---|---|---|\n";
  const json& p = fits.at("parameters");
  for (const auto& pub : published_values()) {
    r << "| " << pub.name << " | " << pub.equation << " | " << pub.value << " | ";
    if (!p.contains(pub.name) || p[pub.name]["value"].is_null()) {
      r << "not measured | - | - | - | - | - |\n";
      continue;
    }
    const Verdict v = verdict_of(p[pub.name], pub);
    r << value_cell(v.value, v.stat) << " | " << (std::isfinite(v.sys) ? digits(v.sys, 2) : std::string("-")) << " | ";
    if (!std::isfinite(v.stat)) {
      r << "- | - | - | undetermined |\n";
      continue;
    }
    r << digits(v.raw, 2) << " | " << digits(v.outside_stat, 2) << " | " << digits(v.distance, 2) << " | "
      << (v.distance <= kVerdictSigmas ? "yes" : "no") << " |\n";
  }
  r << systematics_section(p);
  if (p.contains("beverloo_C"))
    r << "\nBeverloo (2D): Q = C sqrt(g) (D - k d)^(3/2) with C = "
      << with_error(number(p["beverloo_C"]["value"]), number(p["beverloo_C"]["error"])) << " grains per unit time, k = "
      << with_error(number(p["beverloo_k"]["value"]), number(p["beverloo_k"]["error"])) << ".\n";

  const json* per_width = fits.contains("fits") && fits["fits"].contains("eq7_per_width") ? &fits["fits"]["eq7_per_width"] : nullptr;
  if (per_width && per_width->size() > 1) {
    r << "\nEq. (7) for each outlet width alone (one curve for every D assumes the centric profiles collapse):\n\n"
      << "| D | alpha1 | alpha2 | nu | chi2/dof | published set, z |\n|---|---|---|---|---|---|\n";
    for (const auto& [D, f] : by_number(*per_width)) {
      const json& q = (*f)["parameters"];
      auto cell = [&](const char* n) { return q.contains(n) ? with_error(number(q[n]["value"]), number(q[n]["error"])) : std::string("-"); };
      char chi[32];
      std::snprintf(chi, sizeof chi, "%.2f", number((*f)["chi2_per_dof"]));
      r << "| " << D << " | " << cell("alpha1") << " | " << cell("alpha2") << " | " << cell("nu") << " | " << chi << " | "
        << reference_z(*f) << " |\n";
    }
  }
  if (fits.contains("fits")) r << published_curves_section(fits["fits"]) << precision_section(fits["fits"]) << trends_section(fits);

  r << "\n## Collapse of the scaled profiles\n\n" << fits.at("collapse_criterion").get<std::string>() << ".\n\n"
    << "| family | outlet widths | v_y chi2/dof | collapses? | v_y rms spread | phi chi2/dof | collapses? | phi rms spread |\n"
    << "|---|---|---|---|---|---|---|---|\n";
  std::vector<double> e_scores, s_scores, e_spread, s_spread;
  std::vector<std::string> e_fail;
  std::vector<std::pair<std::string, json>> rows;  // by family, then by value (not the keys' text order)
  for (const auto& [k, c] : fits.at("collapse").items()) rows.emplace_back(k, c);
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
    return std::pair{a.second["by"].template get<std::string>(), a.second["value"].template get<double>()} <
           std::pair{b.second["by"].template get<std::string>(), b.second["value"].template get<double>()};
  });
  for (const auto& [k, c] : rows) {
    const double v = c["velocity"]["chi2_per_dof"].is_null() ? NAN : c["velocity"]["chi2_per_dof"].get<double>();
    const double f = c["solid_fraction"]["chi2_per_dof"].is_null() ? NAN : c["solid_fraction"]["chi2_per_dof"].get<double>();
    const double vs = number(c["velocity"]["rms_spread"]), fs = number(c["solid_fraction"]["rms_spread"]);
    r << "| " << k << " | " << c["outlet_widths"] << " | " << v << " | " << (c["velocity_collapses"].get<bool>() ? "yes" : "no")
      << " | " << 100 * vs << "% | " << f << " | " << (c["solid_fraction_collapses"].get<bool>() ? "yes" : "no") << " | "
      << 100 * fs << "% |\n";
    (c["by"] == "e" ? e_scores : s_scores).push_back(v);
    (c["by"] == "e" ? e_spread : s_spread).push_back(vs);
    if (c["by"] == "e" && !c["velocity_collapses"].get<bool>()) e_fail.push_back(k);
  }
  if (!e_scores.empty() && !s_scores.empty()) {
    const double me = median(e_scores), ms = median(s_scores);
    r << "\nMedian v_y chi2/dof: " << digits(me) << " over the e family (" << e_scores.size() << " values), " << digits(ms)
      << " over the s family (" << s_scores.size() << ").\nMedian v_y rms spread: " << digits(100 * median(e_spread), 2)
      << "% over the e family, " << digits(100 * median(s_spread), 2) << "% over the s family (no error bars involved).\n";
  }
  std::vector<std::string> passing;
  double lo = INFINITY, hi = 0;
  for (const auto& [k, c] : rows) {
    if (c["velocity_collapses"].get<bool>()) passing.push_back(k);
    const double vs = number(c["velocity"]["rms_spread"]);
    if (std::isfinite(vs)) lo = std::min(lo, vs), hi = std::max(hi, vs);
  }
  if (!rows.empty()) {
    r << "\n";
    if (passing.empty()) r << "No family's velocity profiles collapse at the noise level, e = 0 included";
    else {
      r << "The velocity profiles collapse at the noise level for:";
      for (const auto& k : passing) r << " " << k;
    }
    r << "; the widths' profiles differ from their common curve by " << digits(100 * lo, 2) << "% to " << digits(100 * hi, 2)
      << "% rms. Self-similarity holds at that level, not at the level of the error bars.\n";
  }
  if (!e_fail.empty()) {
    r << "By e, the velocity profiles fail to collapse at:";
    for (const auto& k : e_fail) r << " " << k;
    r << ".\n";
  }
  if (fits.contains("jammed_members_left_out") && !fits["jammed_members_left_out"].empty()) {
    r << "\n## Jammed members\n\nLeft out of the profiles and fits (no grain passed the outlet for time.jam_after, so "
         "their window is not a steady discharge):";
    for (const auto& j : fits["jammed_members_left_out"]) r << " " << j.get<std::string>() << ";";
    r << "\n";
  }
  if (fits.contains("stationarity") && fits["stationarity"]["members_tested"].get<int>() > 0) {
    const json& st = fits["stationarity"];
    double latest = 0, shortest_transient = INFINITY;
    for (const auto& [k, c] : fits.at("per_configuration").items())
      for (const auto& q : c["stationarity"]) {
        for (const char* s : {"outlet_vy", "discharge"})
          if (q["mser5_steady_from"][s].is_number()) latest = std::max(latest, q["mser5_steady_from"][s].get<double>());
        shortest_transient = std::min(shortest_transient, q["transient"].get<double>());
      }
    r << "\n## Steady state\n\n" << st["test"].get<std::string>() << ".\n\n"
      << count_of(st["members_tested"].get<int>(), "member", "members") << " tested; the latest steady-state start MSER-5 finds is "
      << latest << " time units after the opening (the shortest transient: " << shortest_transient << "). ";
    if (st["not_stationary"].empty()) {
      r << "Every member's sampling window is stationary.\n";
    } else {
      r << "Flagged:";
      for (const auto& m : st["not_stationary"]) r << " " << m.get<std::string>() << ";";
      char expected[32];
      std::snprintf(expected, sizeof expected, "%.1f", 0.0054 * st["members_tested"].get<int>());
      r << " by chance alone, " << expected << " would be expected (|z| > 3 in one of the two series).\n";
      if (fits.contains("without_flagged_members") && !fits["without_flagged_members"].empty()) {
        std::string worst;
        double most = -1;
        for (const auto& [name, z] : fits["without_flagged_members"].items())
          if (z.get<double>() > most) most = z.get<double>(), worst = name;
        r << "Left out (`members steady` in the conventions table), they move no parameter by more than " << digits(most, 2)
          << " of its statistical errors (" << worst << "): " << (most <= 1 ? "they are kept" : "they are kept, and the shift is named here")
          << ".\n";
      }
    }
  }
  return r.str();
}

std::string conventions_report(const std::vector<std::pair<ConventionVariant, json>>& variants) {
  std::ostringstream r;
  r << "# The fits under each convention\n\n"
    << "Each column changes one convention from the default (the paper's reading); `silo analyze DIR --compare`. "
       "A reading the paper leaves open is named in brackets: its shifts make the systematic spread.\n\n";
  for (std::size_t k = 0; k < variants.size(); ++k)
    r << "- (" << k << ") " << variants[k].first.label << (variants[k].first.reading.empty() ? "" : " [" + variants[k].first.reading + "]")
      << ": " << variants[k].second.at("conventions_text").get<std::string>() << "\n";
  r << "\n| parameter | published |";
  for (std::size_t k = 0; k < variants.size(); ++k) r << " (" << k << ") |";
  r << "\n|---|---|";
  for (std::size_t k = 0; k < variants.size(); ++k) r << "---|";
  r << "\n";
  for (const auto& pub : published_values()) {
    r << "| " << pub.name << " | " << pub.value << " |";
    for (const auto& [label, f] : variants) {
      const json& p = f.at("parameters");
      if (!p.contains(pub.name) || p[pub.name]["value"].is_null()) {
        r << " - |";
        continue;
      }
      r << " " << value_cell(number(p[pub.name]["value"]), number(p[pub.name]["error"])) << " |";
    }
    r << "\n";
  }
  return r.str();
}

}  // namespace silo
