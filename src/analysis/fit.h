#pragma once
// Weighted nonlinear least squares: Eigen's (unsupported) Levenberg-Marquardt with a central
// numerical Jacobian. Minimises sum ((y_i - f(x_i; p)) / sigma_i)^2.
//
// Parameter errors are from the covariance (J^T J)^-1 of the weighted residuals at the
// minimum, scaled by the reduced chi^2 (by_chi2: gnuplot's and most fitting tools' convention,
// and the only one for an unweighted fit), or only when chi^2/dof > 1 (up_only): the errors grow
// when the model misses the data by more than the error bars, and are not shrunk below what
// the error bars give when it fits better than they say. R^2 is the weighted coefficient of
// determination 1 - SS_res / SS_tot.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace silo {

using Model = std::function<double(const std::vector<double>& p, double x)>;

enum class CovarianceScaling { by_chi2, up_only };

struct FitProblem {
  std::string name;                 // e.g. "Eq. (7)"
  std::vector<std::string> params;  // names, e.g. {"alpha1", "alpha2", "nu"}
  std::vector<double> start;        // initial guess, one per parameter
  Model model;
  std::vector<double> x, y, sigma;  // data; sigma > 0
  CovarianceScaling covariance = CovarianceScaling::by_chi2;
  // Optional: a parameter set (the published one) tested against the same data and errors.
  std::vector<double> reference{};
};

// A fixed parameter set against the fit: the likelihood-ratio statistic Delta chi^2 =
// chi^2(reference) - chi^2(fit), divided by the same factor as the covariance (chi^2/dof, or
// max(1, chi^2/dof) for up_only) so that a model that misses the data does not by itself
// reject every reference; p from chi^2 with one degree of freedom per parameter, and z the
// two-sided normal deviate with that p.
struct ReferenceTest {
  std::vector<double> value;
  double chi2 = NAN, delta_chi2 = NAN, delta_chi2_scaled = NAN, p_value = NAN, z = NAN;
  double p_value_unscaled = NAN, z_unscaled = NAN;  // of Delta chi^2 itself: the error bars taken as they are
};

struct FitResult {
  std::string name;
  std::vector<std::string> params;
  std::vector<double> value, error;
  std::vector<double> error_from_phi0;  // the part of `error` from phi0's error (Eqs. 11, 12), when carried
  std::string covariance = "by_chi2";
  int points = 0, dof = 0;
  double chi2 = 0, chi2_per_dof = 0, r2 = 0;
  bool converged = false;
  std::string status;  // why it stopped, or why it could not run
  ReferenceTest reference;  // when the problem named one

  double at(const std::string& param) const;           // value; throws if absent
  double error_of(const std::string& param) const;
  nlohmann::json to_json() const;
};

FitResult fit(const FitProblem& problem);

// Error bars for fitting: measured standard errors, floored at `floor_fraction` of their median so
// that a bin whose error happens to be 0 (one sample) does not take the whole weight.
std::vector<double> floored_sigmas(std::vector<double> sigma, double floor_fraction = 0.1);

}  // namespace silo
