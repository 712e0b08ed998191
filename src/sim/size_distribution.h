#pragma once
// The shape of the diameter distribution within d(1 +- p). The paper states "+-10%" only; the
// readings a user may test against each other. Ratios are to the mean-diameter parameter d.
#include <cmath>
#include <numbers>

#include "src/core/random.h"

namespace silo {

enum class SizeDistribution {
  UniformDiameter,  // D/d uniform in [1 - p, 1 + p] (the default)
  UniformArea,      // (D/d)^2 uniform in [(1 - p)^2, (1 + p)^2]: equal area in every size class
  Gaussian,         // 1 + (p/2) z, z standard normal truncated to |z| <= 2
};

// <z^2> of a standard normal truncated to |z| <= 2.
inline double truncated_normal_variance() {
  const double density_at_2 = std::exp(-2.0) / std::sqrt(2 * std::numbers::pi);
  return 1 - 4 * density_at_2 / std::erf(2 / std::sqrt(2.0));
}

// <(D/d)^2>: the mean disc area is pi d^2 / 4 times this.
inline double mean_squared_diameter_ratio(SizeDistribution shape, double p) {
  switch (shape) {
    case SizeDistribution::UniformArea: return 1 + p * p;
    case SizeDistribution::Gaussian: return 1 + p * p / 4 * truncated_normal_variance();
    case SizeDistribution::UniformDiameter: break;
  }
  return 1 + p * p / 3;
}

// One grain's D/d. The uniform-diameter draw is the one every shipped member was filled with.
inline double draw_diameter_ratio(SizeDistribution shape, double p, Rng& rng) {
  switch (shape) {
    case SizeDistribution::UniformArea: {
      const double lo = (1 - p) * (1 - p), hi = (1 + p) * (1 + p);
      return std::sqrt(rng.uniform(lo, hi));
    }
    case SizeDistribution::Gaussian:
      for (;;) {
        const double z = rng.normal();
        if (std::fabs(z) <= 2) return 1 + p / 2 * z;
      }
    case SizeDistribution::UniformDiameter: break;
  }
  return 1 + p * rng.uniform(-1, 1);
}

}  // namespace silo
