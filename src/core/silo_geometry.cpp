#include "src/core/silo_geometry.h"

#include <algorithm>

namespace silo {

std::vector<WallSegment> SiloGeometry::walls(bool outlet_closed) const {
  const double L = -width / 2, R = width / 2;
  std::vector<WallSegment> w;
  if (has_hopper()) {
    // The side walls from where the hopper walls meet them; a hopper wall of zero length (outlet
    // flush with a wall) is left out, as a base segment is.
    const double hl = hopper_top_left(), hr = hopper_top_right();
    w.push_back({{L, hl}, {L, wall_top}});
    w.push_back({{R, hr}, {R, wall_top}});
    if (outlet_left > L) w.push_back({{L, hl}, {outlet_left, 0}});
    if (outlet_right < R) w.push_back({{outlet_right, 0}, {R, hr}});
    if (outlet_closed) w.push_back({{outlet_left, 0}, {outlet_right, 0}});
  } else {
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
  }
  if (base_grain_diameter > 0) {
    // One row from the left wall, whatever the outlet: the closed silo (which every outlet of a
    // sweep settles once and shares) is the same for each, and opening cuts out the discs that
    // reach into the outlet.
    const double db = base_grain_diameter, rb = db / 2;
    for (double x = L + rb; x + rb <= R + 1e-9; x += db)
      if (outlet_closed || x + rb <= outlet_left + 1e-9 || x - rb >= outlet_right - 1e-9) w.push_back({{x, 0}, {x, 0}, rb});
  }
  // Obstacles last: discs as segments of zero length, as the rough base's; plates as capsules.
  for (const Obstacle& o : obstacles) w.push_back({o.a, o.b, o.radius});
  return w;
}

}  // namespace silo
