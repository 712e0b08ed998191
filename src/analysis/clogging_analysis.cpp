#include "src/analysis/clogging_analysis.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "src/analysis/analysis.h"
#include "src/sim/results.h"

namespace silo {

namespace {

double mean_of(const std::vector<double>& v) { return mean_and_error(v).mean; }

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

SizeStatistics size_statistics(const std::vector<double>& sizes, const std::vector<double>& spans) {
  SizeStatistics r;
  r.avalanches = static_cast<long>(sizes.size());
  if (sizes.empty()) return r;
  const MeanAndError m = mean_and_error(sizes);
  r.mean = m.mean, r.mean_error = m.stderr_;
  // The tail above the median: the excess over it is exponential with the scale s0 for an
  // exponential (or geometric) law, whose maximum-likelihood estimate is the mean excess.
  std::vector<double> sorted = sizes;
  std::sort(sorted.begin(), sorted.end());
  r.tail_from = sorted[(sorted.size() - 1) / 2];
  std::vector<double> excess;
  for (const double s : sorted)
    if (s >= r.tail_from) excess.push_back(s - r.tail_from);
  r.tail_avalanches = static_cast<long>(excess.size());
  r.tail_scale = mean_of(excess);
  r.tail_scale_error = r.tail_scale / std::sqrt(static_cast<double>(excess.size()));
  // The geometric law P(s) = (1 - p)^s p has <s> = (1 - p) / p: p = 1 / (<s> + 1).
  r.clog_probability = 1 / (r.mean + 1);
  r.clog_probability_error = r.mean_error / ((r.mean + 1) * (r.mean + 1));
  if (!spans.empty()) {
    const MeanAndError s = mean_and_error(spans);
    r.mean_span = s.mean, r.span_error = s.stderr_;
  }
  return r;
}

MeanSizeLaws fit_mean_size(const std::vector<double>& widths, const std::vector<double>& means,
                           const std::vector<double>& errors) {
  MeanSizeLaws r;
  std::vector<double> x, y, sigma;
  for (std::size_t k = 0; k < widths.size(); ++k)
    if (means[k] > 0 && errors[k] > 0 && std::isfinite(errors[k]))
      x.push_back(widths[k]), y.push_back(std::log(means[k])), sigma.push_back(errors[k] / means[k]);
  const auto n = x.size();
  if (n < 3) return r;
  const double d_max = *std::max_element(x.begin(), x.end()), d_min = *std::min_element(x.begin(), x.end());
  {
    // ln <s> linear in D^2: its least-squares line starts the fit.
    FitProblem p{"<s> = A exp(C D^2)", {"lnA", "C"}, {y.front(), (y.back() - y.front()) / (d_max * d_max - d_min * d_min)},
                 [](const std::vector<double>& q, double D) { return q[0] + q[1] * D * D; }, x, y, sigma,
                 CovarianceScaling::up_only};
    r.exponential = fit(p);
  }
  if (n >= 4) {
    // The critical width lies beyond the widest outlet measured; the fit starts one width past it.
    FitProblem p{"<s> = A (D_c - D)^-gamma", {"lnA", "D_c", "gamma"}, {y.front(), d_max + 1, 2},
                 [](const std::vector<double>& q, double D) {
                   const double gap = q[1] - D;
                   return gap > 0 ? q[0] - q[2] * std::log(gap) : 1e6 + 1e3 * (D - q[1]);  // no divergence before D_c
                 },
                 x, y, sigma, CovarianceScaling::up_only};
    r.power_law = fit(p);
  }
  r.aic_exponential = r.exponential.converged ? r.exponential.chi2 + 2 * 2 : NAN;
  r.aic_power_law = r.power_law.converged ? r.power_law.chi2 + 2 * 3 : NAN;
  if (std::isfinite(r.aic_exponential) && std::isfinite(r.aic_power_law))
    r.preferred = r.aic_power_law < r.aic_exponential ? "power_law" : "exponential";
  else if (std::isfinite(r.aic_exponential))
    r.preferred = "exponential";
  return r;
}

bool is_clogging_results(const std::string& dir) {
  namespace fs = std::filesystem;
  auto scenario_clogs = [](const nlohmann::json& summary) {
    const auto& sc = summary.value("scenario", nlohmann::json::object());
    return sc.contains("clogging") && sc["clogging"].value("avalanches", 0) > 0;
  };
  if (fs::exists(dir + "/summary.json")) return scenario_clogs(read_json_file(dir + "/summary.json"));
  if (!fs::exists(dir + "/sweep.json")) return false;
  const nlohmann::json sweep = read_json_file(dir + "/sweep.json");
  for (const auto& c : sweep.value("configurations", nlohmann::json::array())) {
    const std::string summary = dir + "/" + c.at("folder").get<std::string>() + "/summary.json";
    if (fs::exists(summary)) return scenario_clogs(read_json_file(summary));
  }
  return false;
}

nlohmann::json analyze_clogging(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> folders;
  if (fs::exists(dir + "/summary.json")) {
    folders.push_back(".");
  } else {
    const nlohmann::json sweep = read_json_file(dir + "/sweep.json");  // named: the loop must not outlive it
    for (const auto& c : sweep.at("configurations")) folders.push_back(c.at("folder").get<std::string>());
  }
  nlohmann::json configs = nlohmann::json::array(), missing = nlohmann::json::array();
  // The mean sizes by obstacle (none, or its height): one law over D for each.
  std::map<std::string, std::vector<std::array<double, 3>>> by_obstacle;
  for (const auto& folder : folders) {
    const std::string base = dir + "/" + folder;
    if (!fs::exists(base + "/avalanches.csv") || !fs::exists(base + "/summary.json")) {
      missing.push_back(folder);
      continue;
    }
    const nlohmann::json summary = read_json_file(base + "/summary.json");
    const auto& silo = summary.at("scenario").at("silo");
    const double D = silo.at("outlet").at("width").get<double>();
    const double e = silo.at("outlet").value("center", 0.0);
    std::string obstacle = "none";
    if (silo.contains("obstacles") && silo["obstacles"].is_array() && !silo["obstacles"].empty()) {
      std::ostringstream o;
      const auto& first = silo["obstacles"][0];
      if (first.contains("y")) o << "y = " << first.at("y").get<double>();
      else o << "a plate from y = " << first.at("from").at(1).get<double>() << " to " << first.at("to").at(1).get<double>();
      obstacle = o.str();
    }
    // Rows: member,avalanche,start,duration,grains,pulses,arch_grains,arch_span,arch_apex.
    std::ifstream in(base + "/avalanches.csv");
    std::string line;
    std::getline(in, line);
    std::vector<double> sizes, spans, durations, pulses;
    while (std::getline(in, line)) {
      std::vector<double> f;
      std::stringstream ss(line);
      for (std::string cell; std::getline(ss, cell, ',');) f.push_back(std::stod(cell));
      if (f.size() < 9) throw std::runtime_error(base + "/avalanches.csv: a row with " + std::to_string(f.size()) + " fields, not 9");
      if (f[1] == 0) continue;  // each member's first avalanche starts from the filling
      sizes.push_back(f[4]), durations.push_back(f[3]), pulses.push_back(f[5]);
      if (f[6] > 0) spans.push_back(f[7]);
    }
    const SizeStatistics st = size_statistics(sizes, spans);
    // A picture of a clog: the first member's last one, its grains near the outlet and its arch.
    nlohmann::json example = nullptr;
    for (const auto& f : fs::exists(base + "/members") ? fs::directory_iterator(base + "/members") : fs::directory_iterator()) {
      if (f.path().extension() != ".json") continue;
      const nlohmann::json m = read_json_file(f.path().string()).value("result", nlohmann::json::object());
      const auto grains = m.value("last_clog_grains", std::vector<double>{});
      const auto& list = m.value("avalanches", nlohmann::json::array());
      if (grains.empty() || list.empty()) continue;
      example = {{"member", f.path().stem().string()}, {"grains", grains},
                 {"arch", list.back().at("arch").value("xyr", std::vector<double>{})}};
      break;
    }
    fs::path run = fs::absolute(dir).lexically_normal();  // a single run is named by its folder
    if (run.filename().empty()) run = run.parent_path();
    const std::string label = folder == "." ? run.filename().string() : folder;
    configs.push_back({{"folder", label},
                       {"outlet_width", D},
                       {"outlet_center", e},
                       {"obstacle", obstacle},
                       {"avalanches", st.avalanches},
                       {"mean_size", {{"value", number(st.mean)}, {"error", number(st.mean_error)}}},
                       {"exponential_tail", {{"from", number(st.tail_from)}, {"scale", number(st.tail_scale)},
                                             {"error", number(st.tail_scale_error)}, {"avalanches", st.tail_avalanches}}},
                       {"clog_probability_per_grain", {{"value", number(st.clog_probability)}, {"error", number(st.clog_probability_error)}}},
                       {"arch_span", {{"value", number(st.mean_span)}, {"error", number(st.span_error)}}},
                       {"mean_duration", number(mean_of(durations))},
                       // Pulses it took to start each avalanche: 1 when every pulse breaks its clog.
                       {"pulses_per_avalanche", number(mean_of(pulses))},
                       {"clog_picture", example},
                       {"sizes", sizes}});
    if (st.avalanches >= 2) by_obstacle[obstacle].push_back({D, st.mean, st.mean_error});
  }
  nlohmann::json laws = nlohmann::json::object();
  for (auto& [obstacle, points] : by_obstacle) {
    std::sort(points.begin(), points.end());
    std::vector<double> w, m, e;
    for (const auto& p : points) w.push_back(p[0]), m.push_back(p[1]), e.push_back(p[2]);
    const MeanSizeLaws f = fit_mean_size(w, m, e);
    laws[obstacle] = {{"widths", w},
                      {"exponential", f.exponential.params.empty() ? nlohmann::json(nullptr) : f.exponential.to_json()},
                      {"power_law", f.power_law.params.empty() ? nlohmann::json(nullptr) : f.power_law.to_json()},
                      {"aic_exponential", number(f.aic_exponential)},
                      {"aic_power_law", number(f.aic_power_law)},
                      {"preferred", f.preferred}};
  }
  return {{"kind", "clogging"},
          {"configurations", configs},
          {"mean_size_against_width", laws},
          {"missing", missing},
          {"rules", "each member's first avalanche left out; errors: standard errors over the avalanches, taken as "
                    "independent; the tail fitted above the median size; p = 1 / (<s> + 1); the laws fitted to ln <s>, "
                    "preferred by AIC = chi^2 + 2 k"}};
}

std::string clogging_report(const nlohmann::json& a) {
  std::ostringstream out;
  auto with_error = [](const nlohmann::json& v, const nlohmann::json& e) {
    if (!v.is_number()) return std::string("-");
    char buf[64];
    if (e.is_number()) std::snprintf(buf, sizeof buf, "%.4g +- %.2g", v.get<double>(), e.get<double>());
    else std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
    return std::string(buf);
  };
  out << "# Clogging\n\n" << a.at("rules").get<std::string>() << ".\n\n";
  out << "| configuration | D | obstacle | avalanches | <s> | tail scale s0 | p per grain | arch span | pulses per avalanche |\n"
         "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : a.at("configurations"))
    out << "| " << c.at("folder").get<std::string>() << " | " << c.at("outlet_width").get<double>() << " | "
        << c.at("obstacle").get<std::string>() << " | " << c.at("avalanches").get<long>() << " | "
        << with_error(c["mean_size"]["value"], c["mean_size"]["error"]) << " | "
        << with_error(c["exponential_tail"]["scale"], c["exponential_tail"]["error"]) << " | "
        << with_error(c["clog_probability_per_grain"]["value"], c["clog_probability_per_grain"]["error"]) << " | "
        << with_error(c["arch_span"]["value"], c["arch_span"]["error"]) << " | "
        << with_error(c["pulses_per_avalanche"], nullptr) << " |\n";
  for (const auto& [obstacle, law] : a.at("mean_size_against_width").items()) {
    out << "\n<s> against D (obstacle " << obstacle << "):";
    for (const char* form : {"exponential", "power_law"}) {
      const auto& f = law.at(form);
      if (f.is_null()) continue;
      out << "\n- " << f.at("fit").get<std::string>() << ":";
      for (const auto& [name, p] : f.at("parameters").items()) out << " " << name << " = " << with_error(p.at("value"), p.at("error"));
      out << ", chi2/dof " << with_error(f.at("chi2_per_dof"), nullptr) << (f.at("converged").get<bool>() ? "" : " (did not converge)");
    }
    out << "\n- preferred (AIC): " << (law.at("preferred").get<std::string>().empty() ? "too few widths" : law.at("preferred").get<std::string>()) << "\n";
  }
  if (!a.at("missing").empty()) {
    out << "\nNot finished yet:";
    for (const auto& m : a.at("missing")) out << " " << m.get<std::string>();
    out << "\n";
  }
  return out.str();
}

}  // namespace silo
