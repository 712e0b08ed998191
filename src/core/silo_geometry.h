#pragma once
// The silo as straight wall segments: two side walls and the base on both sides of the outlet.
// A segment's end points are real corners: a disc hanging over the outlet touches the outlet
// corner (the closest point of the base segment is its end), not a phantom continuation.
// Coordinates: x = 0 at the base centre, base at y = 0, side walls at x = -W/2 and x = +W/2.
// A hopper replaces the base on either side of the outlet by walls inclined from the vertical,
// from the outlet's corners up to the side walls, which then begin where they meet them.
#include <algorithm>
#include <cmath>
#include <numbers>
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
  // Fixed in the silo: a disc (a == b, its centre) or a plate, the segment a-b thickened by
  // `radius` on each side (a capsule; 0: a thin plate).
  struct Obstacle {
    Vec2 a, b;
    double radius = 0;
    bool is_disc() const { return a.x == b.x && a.y == b.y; }
    double length() const { return std::hypot(b.x - a.x, b.y - a.y); }
    double area() const { return 2 * radius * length() + std::numbers::pi * radius * radius; }
  };
  std::vector<Obstacle> obstacles;  // inserts, above the outlet say
  double hopper_angle = 0;  // the hopper walls' angle from the vertical, radians in (0, pi/2); 0: a flat base

  bool has_hopper() const { return hopper_angle > 0; }
  // Where each hopper wall meets its side wall (0 on a flat base, and where the outlet is flush
  // with that wall).
  double hopper_top_left() const { return has_hopper() ? (outlet_left + width / 2) / std::tan(hopper_angle) : 0; }
  double hopper_top_right() const { return has_hopper() ? (width / 2 - outlet_right) / std::tan(hopper_angle) : 0; }
  // The area between the hopper walls and the silo's full width below their tops.
  double hopper_missing_area() const {
    return ((outlet_left + width / 2) * hopper_top_left() + (width / 2 - outlet_right) * hopper_top_right()) / 2;
  }

  // Walls of the silo; with `outlet_closed` a lid spans the outlet (filling and settling). A rough
  // base adds its fixed discs after the flat segments: touching, from the left wall, the same for
  // every outlet; an open outlet has those that reach into it cut out.
  std::vector<WallSegment> walls(bool outlet_closed) const;

  // Whether a disc of radius r at (x, y) would overlap an obstacle.
  bool hits_obstacle(double x, double y, double r) const {
    for (const Obstacle& o : obstacles) {
      Vec2 c = o.a;  // the obstacle's point nearest the disc
      if (!o.is_disc()) {
        const Vec2 ab{o.b.x - o.a.x, o.b.y - o.a.y};
        const double t = std::clamp(((x - o.a.x) * ab.x + (y - o.a.y) * ab.y) / (ab.x * ab.x + ab.y * ab.y), 0.0, 1.0);
        c = {o.a.x + t * ab.x, o.a.y + t * ab.y};
      }
      if ((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y) < (r + o.radius) * (r + o.radius)) return true;
    }
    return false;
  }

  // Whether a disc of radius r at (x, y) would stick out of a hopper wall (or lie behind it).
  bool outside_hopper(double x, double y, double r) const {
    if (!has_hopper()) return false;
    const double c = std::cos(hopper_angle), t = std::tan(hopper_angle);
    // Horizontal distances to the wall lines x = left corner - y tan, x = right corner + y tan.
    return (x - (outlet_left - y * t)) * c < r || ((outlet_right + y * t) - x) * c < r;
  }
  // Whether the filling must leave a site free: an obstacle or a hopper wall in the way.
  bool blocks(double x, double y, double r) const { return hits_obstacle(x, y, r) || outside_hopper(x, y, r); }
  // Where the bottom of a disc of radius r at x may sit: 0 on a flat base and over the outlet,
  // over a hopper wall where the disc just clears it.
  double floor_under(double x, double r) const {
    if (!has_hopper()) return 0;
    const double c = std::cos(hopper_angle), t = std::tan(hopper_angle);
    double y = 0;
    if (x < outlet_left + r / c) y = std::max(y, (r / c - (x - outlet_left)) / t);
    if (x > outlet_right - r / c) y = std::max(y, (r / c - (outlet_right - x)) / t);
    return std::max(0.0, y - r);
  }

  bool over_outlet(double x) const { return x >= outlet_left && x <= outlet_right; }
};

}  // namespace silo
