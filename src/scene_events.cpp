#include "src/scene_events.h"

#include <algorithm>
#include <cmath>

namespace silo {

void SceneEvents::after_drift(GrainState& s) {
  const double left = -geom_.width / 2, right = geom_.width / 2;
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double y = s.y[i], x = s.x[i];
    // Where the grain was before this step's drift (x_old = x - dt v_half, exact to round-off).
    const double y_old = y - dt_ * s.vy[i];
    const double x_old = x - dt_ * s.vx[i];
    if ((y_old >= 0) != (y >= 0)) {
      const double x_cross = x_old + (x - x_old) * (y_old / (y_old - y));
      if (geom_.over_outlet(x_cross)) discharged += (y < 0) ? 1 : -1;
      else ++lost;  // through the base
    }
    if (y > 0 && ((x_old >= left) != (x >= left) || (x_old <= right) != (x <= right))) ++lost;  // through a side wall
    if (y < -reinsert_below_) reinsert(s, i);
  }
}

void SceneEvents::reinsert(GrainState& s, std::size_t i) {
  // A random x, then just above the highest grain in the column the grain will occupy (every
  // grain whose disc reaches within r of that x): it cannot overlap anything, and it lands on
  // the local surface of the pile instead of stacking on the grains still in flight elsewhere.
  const double r = s.radius[i];
  const double x = rng_.uniform(-geom_.width / 2 + r, geom_.width / 2 - r);
  double top = 0;
  for (std::size_t j = 0; j < s.size(); ++j)
    if (j != i && std::fabs(s.x[j] - x) < r + s.radius[j]) top = std::max(top, s.y[j] + s.radius[j]);
  s.x[i] = x;
  s.y[i] = top + r + 1e-3 * r;
  ++reinserted;
}
}  // namespace silo
