#include "src/analysis/fit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

namespace silo {
namespace {

// The weighted residuals in the form Eigen's solver and NumericalDiff expect.
struct Residuals {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;

  const FitProblem* p = nullptr;
  int inputs() const { return static_cast<int>(p->start.size()); }
  int values() const { return static_cast<int>(p->x.size()); }
  int operator()(const Eigen::VectorXd& q, Eigen::VectorXd& r) const {
    const std::vector<double> params(q.data(), q.data() + q.size());
    for (std::size_t i = 0; i < p->x.size(); ++i) {
      const double f = p->model(params, p->x[i]);
      // Outside the model's domain (a negative base under a power): a large, finite residual
      // steers the solver back instead of poisoning it with NaN.
      r[static_cast<Eigen::Index>(i)] = std::isfinite(f) ? (p->y[i] - f) / p->sigma[i] : 1e6;
    }
    return 0;
  }
};

}  // namespace

double FitResult::at(const std::string& param) const {
  for (std::size_t k = 0; k < params.size(); ++k)
    if (params[k] == param) return value[k];
  throw std::out_of_range(name + ": no parameter " + param);
}

double FitResult::error_of(const std::string& param) const {
  for (std::size_t k = 0; k < params.size(); ++k)
    if (params[k] == param) return error[k];
  throw std::out_of_range(name + ": no parameter " + param);
}

nlohmann::json FitResult::to_json() const {
  nlohmann::json p = nlohmann::json::object();
  for (std::size_t k = 0; k < params.size(); ++k) {
    p[params[k]] = {{"value", value[k]}, {"error", error[k]}};
    if (k < error_from_phi0.size()) p[params[k]]["error_from_phi0"] = error_from_phi0[k];
  }
  nlohmann::json out = {{"fit", name},        {"parameters", p},      {"points", points},  {"dof", dof}, {"chi2", chi2},
                        {"chi2_per_dof", chi2_per_dof}, {"r2", r2}, {"converged", converged}, {"status", status},
                        {"covariance", covariance}};
  if (!reference.value.empty()) {
    nlohmann::json v = nlohmann::json::object();
    for (std::size_t k = 0; k < params.size() && k < reference.value.size(); ++k) v[params[k]] = reference.value[k];
    auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
    out["reference"] = {{"parameters", v}, {"chi2", number(reference.chi2)}, {"delta_chi2", number(reference.delta_chi2)},
                        {"delta_chi2_scaled", number(reference.delta_chi2_scaled)}, {"p_value", number(reference.p_value)},
                        {"z", number(reference.z)}, {"p_value_unscaled", number(reference.p_value_unscaled)},
                        {"z_unscaled", number(reference.z_unscaled)}};
  }
  return out;
}

std::vector<double> floored_sigmas(std::vector<double> sigma, double floor_fraction) {
  std::vector<double> positive;
  for (double s : sigma)
    if (s > 0 && std::isfinite(s)) positive.push_back(s);
  if (positive.empty()) {
    std::fill(sigma.begin(), sigma.end(), 1.0);  // no error bars at all: an unweighted fit
    return sigma;
  }
  std::nth_element(positive.begin(), positive.begin() + static_cast<long>(positive.size() / 2), positive.end());
  const double floor = floor_fraction * positive[positive.size() / 2];
  for (double& s : sigma) s = std::isfinite(s) ? std::max(s, floor) : floor;
  return sigma;
}

FitResult fit(const FitProblem& problem) {
  FitResult out;
  out.name = problem.name;
  out.params = problem.params;
  out.covariance = problem.covariance == CovarianceScaling::by_chi2 ? "by_chi2" : "up_only";
  out.value = problem.start;
  out.error.assign(problem.start.size(), NAN);
  out.points = static_cast<int>(problem.x.size());
  const int n = out.points, m = static_cast<int>(problem.start.size());
  out.dof = n - m;
  if (problem.y.size() != problem.x.size() || problem.sigma.size() != problem.x.size())
    throw std::invalid_argument(problem.name + ": x, y and sigma differ in length");
  if (out.dof <= 0) {
    out.status = "not enough points (" + std::to_string(n) + ") for " + std::to_string(m) + " parameters";
    return out;
  }
  Residuals res;
  res.p = &problem;
  Eigen::NumericalDiff<Residuals, Eigen::Central> diff(res);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Residuals, Eigen::Central>> lm(diff);
  lm.parameters.maxfev = 4000;
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(problem.start.data(), m);
  const auto info = lm.minimize(q);
  using Status = Eigen::LevenbergMarquardtSpace::Status;
  out.converged = info == Status::RelativeReductionTooSmall || info == Status::RelativeErrorTooSmall ||
                  info == Status::RelativeErrorAndReductionTooSmall || info == Status::CosinusTooSmall ||
                  info == Status::FtolTooSmall || info == Status::XtolTooSmall;  // at machine precision
  static const char* const names[] = {"not started", "running", "improper input", "converged (relative reduction)",
                                      "converged (relative error)", "converged (relative error and reduction)",
                                      "converged (gradient orthogonal)", "too many function evaluations",
                                      "ftol too small", "xtol too small", "gtol too small", "user asked"};
  const int code = static_cast<int>(info) + 2;
  out.status = code >= 0 && code < 12 ? names[code] : "unknown";

  Eigen::VectorXd r(n);
  res(q, r);
  out.chi2 = r.squaredNorm();
  out.chi2_per_dof = out.chi2 / out.dof;
  Eigen::MatrixXd J(n, m);
  diff.df(q, J);  // of the residuals: -df/dp / sigma
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(JtJ);
  for (int k = 0; k < m; ++k) out.value[static_cast<std::size_t>(k)] = q[k];
  if (lu.isInvertible()) {
    const double scale = problem.covariance == CovarianceScaling::by_chi2 ? out.chi2_per_dof : std::max(1.0, out.chi2_per_dof);
    const Eigen::MatrixXd cov = lu.inverse() * scale;
    for (int k = 0; k < m; ++k) out.error[static_cast<std::size_t>(k)] = std::sqrt(std::max(0.0, cov(k, k)));
  } else {
    out.converged = false;
    out.status += "; the parameters are degenerate (singular J^T J): no errors";
  }
  // Weighted R^2 about the weighted mean.
  double sw = 0, swy = 0;
  for (int i = 0; i < n; ++i) {
    const double w = 1 / (problem.sigma[static_cast<std::size_t>(i)] * problem.sigma[static_cast<std::size_t>(i)]);
    sw += w, swy += w * problem.y[static_cast<std::size_t>(i)];
  }
  double ss_tot = 0;
  for (int i = 0; i < n; ++i) {
    const double d = (problem.y[static_cast<std::size_t>(i)] - swy / sw) / problem.sigma[static_cast<std::size_t>(i)];
    ss_tot += d * d;
  }
  out.r2 = ss_tot > 0 ? 1 - out.chi2 / ss_tot : 0;
  if (problem.reference.size() == problem.start.size()) {
    ReferenceTest& t = out.reference;
    t.value = problem.reference;
    Eigen::VectorXd rr(n);
    res(Eigen::Map<const Eigen::VectorXd>(problem.reference.data(), m), rr);
    t.chi2 = rr.squaredNorm();
    t.delta_chi2 = t.chi2 - out.chi2;
    const double scale = problem.covariance == CovarianceScaling::by_chi2 ? out.chi2_per_dof : std::max(1.0, out.chi2_per_dof);
    t.delta_chi2_scaled = std::max(0.0, t.delta_chi2) / scale;
    t.p_value = boost::math::cdf(boost::math::complement(boost::math::chi_squared(m), t.delta_chi2_scaled));
    // Beyond about 37 sigma p underflows; the deviate is then reported as infinite.
    auto z_of = [](double p) { return p > 0 ? boost::math::quantile(boost::math::complement(boost::math::normal(), p / 2)) : INFINITY; };
    t.z = z_of(t.p_value);
    t.p_value_unscaled = boost::math::cdf(boost::math::complement(boost::math::chi_squared(m), std::max(0.0, t.delta_chi2)));
    t.z_unscaled = z_of(t.p_value_unscaled);
  }
  return out;
}

}  // namespace silo
