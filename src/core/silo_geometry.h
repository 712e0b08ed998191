#pragma once
// The silo as straight wall segments: two side walls and the base on both sides of the outlet.
// A segment's end points are real corners: a disc hanging over the outlet touches the outlet
// corner (the closest point of the base segment is its end), not a phantom continuation.
// Coordinates: x = 0 at the base centre, base at y = 0, side walls at x = -W/2 and x = +W/2.
#include <vector>

#include "contact/vec2.h"

namespace silo {

// A segment swept by a disc of `radius` (a capsule); a fixed grain is one of zero length. A disc
// of radius r touches it where its centre is nearer than r + radius to the segment.
struct WallSegment {
  Vec2 a, b;
  double radius = 0;
};

struct SiloGeometry {
  double width = 40;
  double outlet_left = -5;   // x of the outlet's left corner, e - D/2
  double outlet_right = 5;   // x of the outlet's right corner, e + D/2
  double wall_top = 1e6;     // side walls reach this high (far above any grain)
  double base_grain_diameter = 0;  // > 0: fixed discs along the base, centred on y = 0 (a rough base)
  struct Obstacle {
    double x = 0, y = 0, radius = 0;
  };
  std::vector<Obstacle> obstacles;  // fixed discs inside the silo (an insert above the outlet)

  // Walls of the silo; with `outlet_closed` a lid spans the outlet (filling and settling). A rough
  // base adds its fixed discs after the flat segments: touching, from the left wall, the same for
  // every outlet; an open outlet has those that reach into it cut out.
  std::vector<WallSegment> walls(bool outlet_closed) const;

  // Whether a disc of radius r at (x, y) would overlap an obstacle.
  bool hits_obstacle(double x, double y, double r) const {
    for (const Obstacle& o : obstacles)
      if ((x - o.x) * (x - o.x) + (y - o.y) * (y - o.y) < (r + o.radius) * (r + o.radius)) return true;
    return false;
  }

  bool over_outlet(double x) const { return x >= outlet_left && x <= outlet_right; }
};

}  // namespace silo
