#pragma once
// How well a family of scaled profiles (one per outlet width D) collapses onto one curve, as a
// number: at common abscissae xbar_k the profiles are interpolated linearly (values and standard
// errors), their error-weighted mean is the common curve there, and
//     chi^2 / dof = sum_k sum_D ((y_D(x_k) - ybar(x_k)) / sigma_D(x_k))^2 / sum_k (n_k - 1),
// n_k the number of profiles that cover x_k. About 1: the profiles agree within their error bars
// (they collapse); much more: they differ by more than the noise. Profiles only count where they
// have data on both sides of x_k (no extrapolation). rms_spread measures the same without error
// bars, relative to the curve.
#include <vector>

#include <nlohmann/json.hpp>

namespace silo {

struct Curve {
  std::vector<double> x, y, sigma;  // sorted by x
};

struct CollapseScore {
  double chi2_per_dof = 0;
  int dof = 0;
  int curves = 0;
  double worst_x = 0, worst_chi2 = 0;  // the abscissa contributing most
  // The same spread without the error bars: rms of y_D - ybar over all points, divided by the rms
  // of ybar (robust where the error bars themselves are uncertain, e.g. from 2 members).
  double rms_spread = 0;
  nlohmann::json to_json() const;
};

// The median of a family's scores: the middle value, or the mean of the two middle ones of an
// even count (NAN for none).
double median(std::vector<double> v);

// Abscissae from -extent to extent in steps of `step`.
CollapseScore collapse_score(const std::vector<Curve>& curves, double extent = 0.95, double step = 0.05);

}  // namespace silo
