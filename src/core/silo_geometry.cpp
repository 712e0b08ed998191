#include "src/core/silo_geometry.h"

#include <algorithm>

namespace silo {

std::vector<WallSegment> SiloGeometry::walls(bool outlet_closed) const {
  const double L = -width / 2, R = width / 2;
  std::vector<WallSegment> w;
  w.push_back({{L, 0}, {L, wall_top}});
  w.push_back({{R, 0}, {R, wall_top}});
  if (outlet_closed) {
    w.push_back({{L, 0}, {R, 0}});
  } else {
    // A base segment of zero length (outlet flush with a wall, s = 0) is left out: the wall's
    // lower end is then the outlet corner.
    if (outlet_left > L) w.push_back({{L, 0}, {outlet_left, 0}});
    if (outlet_right < R) w.push_back({{outlet_right, 0}, {R, 0}});
  }
  if (base_grain_diameter > 0) {
    const double db = base_grain_diameter, rb = db / 2;
    for (double x = outlet_left - rb; x - rb >= L - 1e-12; x -= db) w.push_back({{x, 0}, {x, 0}, rb});
    for (double x = outlet_right + rb; x + rb <= R + 1e-12; x += db) w.push_back({{x, 0}, {x, 0}, rb});
  }
  return w;
}

}  // namespace silo
