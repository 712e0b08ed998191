#include "src/analysis/paper_fits.h"

#include <algorithm>
#include <cmath>
#include <functional>

namespace silo {
namespace {

double xbar_of(const ConfigResult& c, const ProfileRow& r) { return 2 * (r.x - c.e) / c.D; }

// s = 0: the outlet touches the right wall; the paper leaves out the bins "up to the distance of
// one mean particle diameter from the side wall", that one included (Conventions::WallRule).
bool near_wall_excluded(const ConfigResult& c, const ProfileRow& r) {
  if (c.s >= 0.5 * c.diameter) return false;
  const double gap = c.W / 2 - r.x;
  return c.conventions.wall_rule == Conventions::WallRule::up_to_1d ? gap <= c.diameter + 1e-9 : gap < c.diameter - 1e-9;
}

double positive_power(double base, double exponent) { return base > 0 ? std::pow(base, exponent) : 0.0; }

void append(ScaledPoints& all, const ScaledPoints& p) {
  all.x.insert(all.x.end(), p.x.begin(), p.x.end());
  all.y.insert(all.y.end(), p.y.begin(), p.y.end());
  all.sigma.insert(all.sigma.end(), p.sigma.begin(), p.sigma.end());
}

FitProblem problem_of(const std::string& name, std::vector<std::string> params, std::vector<double> start, Model model,
                      const ScaledPoints& p, const Conventions& conv) {
  FitProblem f{name, std::move(params), std::move(start), std::move(model), p.x, p.y, floored_sigmas(p.sigma)};
  if (conv.weights == Conventions::Weights::unweighted) {
    std::fill(f.sigma.begin(), f.sigma.end(), 1.0);
    f.covariance = CovarianceScaling::by_chi2;  // no error bars: the residuals give the scale
  } else {
    f.covariance = conv.shrink_covariance ? CovarianceScaling::by_chi2 : CovarianceScaling::up_only;
  }
  return f;
}

Conventions conventions_of(const std::vector<const ConfigResult*>& cs) { return cs.empty() ? Conventions{} : cs.front()->conventions; }

// phi0's error in the solid-fraction fits: each configuration's phi0 moved by its error, the fit
// repeated, and the parameters' shifts added in quadrature (the configurations' phi0 are
// independent; within one, every point shares it, which a per-point error would not say).
FitResult with_phi0_error(const std::vector<const ConfigResult*>& cs,
                          const std::function<FitResult(const std::vector<const ConfigResult*>&)>& fit_of) {
  FitResult f = fit_of(cs);
  if (!f.converged || !conventions_of(cs).phi0_error) return f;
  std::vector<double> extra(f.value.size(), 0.0);
  for (std::size_t k = 0; k < cs.size(); ++k) {
    if (!(std::isfinite(cs[k]->phi0_stderr) && cs[k]->phi0_stderr > 0)) continue;
    ConfigResult moved = *cs[k];
    moved.phi0 = (std::isfinite(moved.phi0) ? moved.phi0 : centre_solid_fraction(moved)) + moved.phi0_stderr;
    std::vector<const ConfigResult*> shifted = cs;
    shifted[k] = &moved;
    const FitResult g = fit_of(shifted);
    if (!g.converged) continue;
    for (std::size_t p = 0; p < extra.size(); ++p) extra[p] += (g.value[p] - f.value[p]) * (g.value[p] - f.value[p]);
  }
  f.error_from_phi0.resize(extra.size());
  for (std::size_t p = 0; p < extra.size(); ++p) {
    f.error_from_phi0[p] = std::sqrt(extra[p]);
    f.error[p] = std::sqrt(f.error[p] * f.error[p] + extra[p]);
  }
  return f;
}

}  // namespace

// A bin that straddles an outlet corner (its centre within half a bin of it), when the
// conventions leave those out.
bool corner_excluded(const ConfigResult& c, const ProfileRow& r) {
  if (c.conventions.corner_bins == Conventions::CornerBins::keep || c.profile.size() < 2) return false;
  const double half_bin = (c.profile[1].x - c.profile[0].x) / 2;
  return std::fabs(std::fabs(r.x - c.e) - c.D / 2) < half_bin - 1e-9;
}

bool in_velocity_fit(const ConfigResult& c, const ProfileRow& r) {
  return std::fabs(xbar_of(c, r)) <= 1 + 1e-9 && !near_wall_excluded(c, r) && !corner_excluded(c, r) && r.samples > 0;
}

bool in_solid_fraction_fit(const ConfigResult& c, const ProfileRow& r) {
  return std::fabs(xbar_of(c, r)) < 1 - 1e-9 && !near_wall_excluded(c, r) && !corner_excluded(c, r) && r.samples > 0;
}

ScaledPoints scaled_velocity(const ConfigResult& c) {
  ScaledPoints p;
  const double scale = std::sqrt(c.gravity * c.D);
  for (const auto& r : c.profile) {
    if (!in_velocity_fit(c, r)) continue;
    p.x.push_back(xbar_of(c, r)), p.y.push_back(-r.vy / scale), p.sigma.push_back(r.vy_stderr / scale);
  }
  return p;
}

std::vector<std::pair<std::size_t, double>> centre_weights(const ConfigResult& c) {
  if (c.conventions.phi0 == Conventions::Phi0::peak) {
    std::size_t best = c.profile.size();
    for (std::size_t k = 0; k < c.profile.size(); ++k)
      if (in_solid_fraction_fit(c, c.profile[k]) && (best == c.profile.size() || c.profile[k].phi > c.profile[best].phi)) best = k;
    if (best == c.profile.size()) return {};
    return {{best, 1.0}};
  }
  // The bins nearest the centre on each side; their linear interpolation at xbar = 0.
  std::size_t left = c.profile.size(), right = c.profile.size();
  for (std::size_t k = 0; k < c.profile.size(); ++k) {
    const double xb = xbar_of(c, c.profile[k]);
    if (xb <= 1e-12 && (left == c.profile.size() || xb > xbar_of(c, c.profile[left]))) left = k;
    if (xb >= -1e-12 && (right == c.profile.size() || xb < xbar_of(c, c.profile[right]))) right = k;
  }
  if (left == c.profile.size() || right == c.profile.size()) return {};
  const double xl = xbar_of(c, c.profile[left]), xr = xbar_of(c, c.profile[right]);
  if (xr - xl < 1e-12) return {{left, 1.0}};
  const double wr = (0 - xl) / (xr - xl);
  return {{left, 1 - wr}, {right, wr}};
}

double centre_solid_fraction(const ConfigResult& c) {
  const auto w = centre_weights(c);
  if (w.empty()) return NAN;
  double phi0 = 0;
  for (const auto& [k, wk] : w) phi0 += wk * c.profile[k].phi;
  return phi0;
}

ScaledPoints scaled_solid_fraction(const ConfigResult& c) {
  ScaledPoints p;
  const double phi0 = std::isfinite(c.phi0) ? c.phi0 : centre_solid_fraction(c);
  if (!(phi0 > 0)) return p;
  for (const auto& r : c.profile) {
    if (!in_solid_fraction_fit(c, r)) continue;
    p.x.push_back(xbar_of(c, r)), p.y.push_back(r.phi / phi0), p.sigma.push_back(r.phi_stderr / phi0);
  }
  return p;
}

double eq7_centric_velocity(const std::vector<double>& p, double x) { return p[0] * positive_power(1 - p[1] * x * x, p[2]); }

double eq8_eccentric_velocity(const std::vector<double>& p, double x) {
  return p[0] * x + p[1] * positive_power(1 - p[2] * x * x, p[3]);
}

double eq9_alpha_of_s(const std::vector<double>& p, double s) { return p[0] / (1 + p[1] * s) * std::exp(-p[2] * s); }

double eq11_centric_solid_fraction(const std::vector<double>& p, double x) { return positive_power(1 - x * x, p[0]); }

double eq12_eccentric_solid_fraction(const std::vector<double>& p, double x) {
  return positive_power(1 - x * x, p[0]) * std::exp(-p[1] * x);
}

double power_law_decrease(const std::vector<double>& p, double s) { return p[0] - p[1] * std::pow(s, p[2]); }

double beverloo_2d(const std::vector<double>& p, double D) { return p[0] * positive_power(D - p[1], 1.5); }

FitResult fit_eq7(const std::vector<const ConfigResult*>& centric, const std::vector<double>& published) {
  ScaledPoints all;
  for (const auto* c : centric) append(all, scaled_velocity(*c));
  FitProblem f = problem_of("Eq. (7)", {"alpha1", "alpha2", "nu"}, {1.9, 0.95, 0.5}, eq7_centric_velocity, all, conventions_of(centric));
  f.reference = published;
  return fit(f);
}

FitResult fit_eq11(const std::vector<const ConfigResult*>& centric, const std::vector<double>& published) {
  return with_phi0_error(centric, [&published](const std::vector<const ConfigResult*>& cs) {
    ScaledPoints all;
    for (const auto* c : cs) append(all, scaled_solid_fraction(*c));
    FitProblem f = problem_of("Eq. (11)", {"eta"}, {0.1}, eq11_centric_solid_fraction, all, conventions_of(cs));
    f.reference = published;
    return fit(f);
  });
}

FitResult fit_eq8(const std::vector<const ConfigResult*>& same_s, const std::string& name, const std::vector<double>& published) {
  ScaledPoints all;
  for (const auto* c : same_s) append(all, scaled_velocity(*c));
  // Eq. (8) has local minima with gamma > 1, where the profile is pinned to 0 before the
  // corners: a few starts (the centric shape among them), the lowest chi^2 kept.
  FitResult best;
  bool have = false;
  for (const std::vector<double>& start : {std::vector<double>{0.1, 1.9, 0.95, 0.45}, std::vector<double>{0, 1.88, 0.98, 0.49},
                                           std::vector<double>{0.2, 1.8, 0.9, 0.5}}) {
    FitProblem problem = problem_of(name, {"alpha", "beta", "gamma", "mu"}, start, eq8_eccentric_velocity, all, conventions_of(same_s));
    problem.reference = published;
    FitResult f = fit(problem);
    if (!have || (f.converged && (!best.converged || f.chi2 < best.chi2))) best = std::move(f), have = true;
  }
  return best;
}

FitResult fit_eq12(const std::vector<const ConfigResult*>& same_s, const std::string& name, const std::vector<double>& published) {
  return with_phi0_error(same_s, [&name, &published](const std::vector<const ConfigResult*>& cs) {
    ScaledPoints all;
    for (const auto* c : cs) append(all, scaled_solid_fraction(*c));
    FitProblem f = problem_of(name, {"xi", "C"}, {0.1, 0.0}, eq12_eccentric_solid_fraction, all, conventions_of(cs));
    f.reference = published;
    return fit(f);
  });
}

FitResult fit_beverloo(const std::vector<const ConfigResult*>& centric) {
  ScaledPoints p;
  for (const auto* c : centric) {
    p.x.push_back(c->D);
    p.y.push_back(c->rate.mean / std::sqrt(c->gravity));
    p.sigma.push_back(c->rate.stderr_ / std::sqrt(c->gravity));
  }
  return fit(problem_of("Beverloo 2D", {"C", "k"}, {1.0, 1.0}, beverloo_2d, p, conventions_of(centric)));
}

FitResult fit_eq10(const std::vector<double>& s, const std::vector<double>& mu, const std::vector<double>& mu_err, double nu,
                   const Conventions& conv, const std::vector<double>& published) {
  Model m = [nu](const std::vector<double>& p, double x) { return nu - p[0] * std::exp(-p[1] * x); };
  FitProblem f{"Eq. (10)", {"A", "B"}, {0.2, 0.5}, m, s, mu, floored_sigmas(mu_err)};
  f.covariance = conv.shrink_covariance ? CovarianceScaling::by_chi2 : CovarianceScaling::up_only;
  f.reference = published;
  return fit(f);
}

const std::vector<Published>& published_values() {
  static const std::vector<Published> v = {
      {"alpha1", "Eq. (7)", 1.88, 0.005},   {"alpha2", "Eq. (7)", 0.98, 0.005},    {"nu", "Eq. (7)", 0.49, 0.005},
      {"beta", "Eq. (8), mean over s", 1.86, 0.005}, {"gamma", "Eq. (8), mean over s", 0.98, 0.005},
      {"a", "Eq. (9)", 0.42, 0.005},        {"b", "Eq. (9)", 1.07, 0.005},         {"c", "Eq. (9)", 0.046, 0.0005},
      {"A", "Eq. (10)", 0.17, 0.005},       {"B", "Eq. (10)", 0.59, 0.005},        {"eta", "Eq. (11)", 0.083, 0.0005},
      {"xi_s0", "Eq. (12), s = 0", 0.089, 0.0005}, {"C_s0", "Eq. (12), s = 0", -0.0425, 0.00005},
      {"c1", "Eq. (13)", 0.025, 0.0005},    {"d1", "Eq. (13)", 0.0005, 0.00005},   {"lambda1", "Eq. (13)", 1.5, 0.05},
      {"c2", "Eq. (14)", 0.17, 0.005},      {"d2", "Eq. (14)", 0.053, 0.0005},     {"lambda2", "Eq. (14)", 0.2, 0.05},
  };
  return v;
}

LambdaProfile power_law_lambda_profile(const std::vector<double>& s, const std::vector<double>& y, const std::vector<double>& sigma) {
  LambdaProfile p;
  p.points = static_cast<int>(s.size());
  if (s.size() < 3) return p;
  auto weighted = [&](const std::function<double(double)>& basis, double& c, double& d) {
    // Minimise sum ((y - c + d b(s)) / sigma)^2: the 2 x 2 normal equations.
    double S = 0, Sb = 0, Sbb = 0, Sy = 0, Sby = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double w = 1 / (sigma[i] * sigma[i]), b = basis(s[i]);
      S += w, Sb += w * b, Sbb += w * b * b, Sy += w * y[i], Sby += w * b * y[i];
    }
    const double det = S * Sbb - Sb * Sb;
    c = (Sbb * Sy - Sb * Sby) / det, d = -(S * Sby - Sb * Sy) / det;
    double chi2 = 0;
    for (std::size_t i = 0; i < s.size(); ++i) chi2 += std::pow((y[i] - (c - d * basis(s[i]))) / sigma[i], 2);
    return chi2;
  };
  const int steps = 20;
  for (int k = 0; k <= steps; ++k) {
    const double lambda = 0.05 * std::pow(10 / 0.05, static_cast<double>(k) / steps);
    double c, d;
    const double chi2 = weighted([lambda](double x) { return std::pow(x, lambda); }, c, d);
    p.lambda.push_back(lambda), p.chi2.push_back(chi2), p.c.push_back(c), p.d.push_back(d);
  }
  double S = 0, Sy = 0;
  for (std::size_t i = 0; i < s.size(); ++i) S += 1 / (sigma[i] * sigma[i]), Sy += y[i] / (sigma[i] * sigma[i]);
  p.constant = Sy / S;
  p.constant_chi2 = 0;
  for (std::size_t i = 0; i < s.size(); ++i) p.constant_chi2 += std::pow((y[i] - p.constant) / sigma[i], 2);
  p.constant_error = std::sqrt(std::max(1.0, p.constant_chi2 / static_cast<double>(s.size() - 1)) / S);
  return p;
}

nlohmann::json LambdaProfile::to_json() const {
  return {{"lambda", lambda}, {"chi2", chi2}, {"c", c}, {"d", d}, {"points", points},
          {"constant", constant}, {"constant_error", constant_error}, {"constant_chi2", constant_chi2}};
}

std::vector<double> published(const std::vector<std::string>& names) {
  std::vector<double> out;
  for (const auto& n : names) {
    const auto& all = published_values();
    const auto it = std::find_if(all.begin(), all.end(), [&n](const Published& p) { return p.name == n; });
    if (it == all.end()) throw std::logic_error("no published value of " + n);
    out.push_back(it->value);
  }
  return out;
}

std::vector<double> published_eq8_at(double s) {
  const auto p = published({"a", "b", "c", "beta", "gamma", "nu", "A", "B"});
  return {eq9_alpha_of_s({p[0], p[1], p[2]}, s), p[3], p[4], p[5] - p[6] * std::exp(-p[7] * s)};
}

std::vector<double> published_eq12_at(double s) {
  if (s == 0) return published({"xi_s0", "C_s0"});
  const auto c = published({"c1", "d1", "lambda1"}), x = published({"c2", "d2", "lambda2"});
  return {power_law_decrease(x, s), power_law_decrease(c, s)};
}

}  // namespace silo
