#include "src/analysis/collapse.h"

#include <algorithm>
#include <cmath>

namespace silo {
namespace {

// Linear interpolation of y and sigma at x; false outside the curve's data.
bool interpolate(const Curve& c, double x, double& y, double& s) {
  for (std::size_t i = 0; i + 1 < c.x.size(); ++i) {
    if (c.x[i] <= x && x <= c.x[i + 1]) {
      const double h = c.x[i + 1] - c.x[i];
      const double t = h > 0 ? (x - c.x[i]) / h : 0;
      y = c.y[i] + t * (c.y[i + 1] - c.y[i]);
      // Independent errors of the two bins, combined with the interpolation weights.
      s = std::hypot((1 - t) * c.sigma[i], t * c.sigma[i + 1]);
      return s > 0 && std::isfinite(y);
    }
  }
  return false;
}

}  // namespace

nlohmann::json CollapseScore::to_json() const {
  return {{"chi2_per_dof", chi2_per_dof}, {"dof", dof}, {"curves", curves}, {"worst_xbar", worst_x},
          {"worst_chi2", worst_chi2}, {"rms_spread", rms_spread}};
}

CollapseScore collapse_score(const std::vector<Curve>& curves, double extent, double step) {
  CollapseScore out;
  out.curves = static_cast<int>(curves.size());
  double chi2 = 0, dev2 = 0, curve2 = 0;
  long points = 0;
  const int n = static_cast<int>(std::lround(2 * extent / step));
  for (int k = 0; k <= n; ++k) {
    const double x = -extent + k * step;
    std::vector<double> ys, ss;
    for (const auto& c : curves) {
      double y, s;
      if (interpolate(c, x, y, s)) ys.push_back(y), ss.push_back(s);
    }
    if (ys.size() < 2) continue;
    double sw = 0, swy = 0;
    for (std::size_t i = 0; i < ys.size(); ++i) sw += 1 / (ss[i] * ss[i]), swy += ys[i] / (ss[i] * ss[i]);
    const double mean = swy / sw;
    double here = 0;
    for (std::size_t i = 0; i < ys.size(); ++i) {
      here += (ys[i] - mean) * (ys[i] - mean) / (ss[i] * ss[i]);
      dev2 += (ys[i] - mean) * (ys[i] - mean), curve2 += mean * mean, ++points;
    }
    chi2 += here;
    out.dof += static_cast<int>(ys.size()) - 1;
    if (here > out.worst_chi2) out.worst_chi2 = here, out.worst_x = x;
  }
  out.chi2_per_dof = out.dof > 0 ? chi2 / out.dof : NAN;
  out.rms_spread = points > 0 && curve2 > 0 ? std::sqrt(dev2 / curve2) : NAN;
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

}  // namespace silo
