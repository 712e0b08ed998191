#pragma once
// The area a disc shares with an axis-aligned rectangle, in closed form: the exact area-overlap
// kernel of the solid fraction (sampling.phi_kernel = "area"), where Eq. (6) counts a disc's whole
// area in the bin that holds its centre (which lets phi exceed 1 beside a wall).
#include <algorithm>
#include <cmath>
#include <numbers>

namespace silo {

namespace disc_overlap_detail {

// The disc of radius r at the origin with X >= x: a circular segment.
inline double segment(double x, double r) {
  x = std::clamp(x, -r, r);
  return r * r * std::acos(x / r) - x * std::sqrt(r * r - x * x);
}

// The disc with X >= x and Y >= y. Reflections reduce every corner to x, y >= 0, where the
// region is the part of the disc above y from X = x to where the circle meets Y = y.
inline double quadrant(double x, double y, double r) {
  x = std::clamp(x, -r, r), y = std::clamp(y, -r, r);
  if (x < 0) return segment(y, r) - quadrant(-x, y, r);
  if (y < 0) return segment(x, r) - quadrant(x, -y, r);
  if (x * x + y * y >= r * r) return 0;
  const double v = std::sqrt(r * r - y * y);
  auto integral = [r](double t) { return 0.5 * (t * std::sqrt(std::max(0.0, r * r - t * t)) + r * r * std::asin(std::clamp(t / r, -1.0, 1.0))); };
  return integral(v) - integral(x) - y * (v - x);
}

}  // namespace disc_overlap_detail

// Area of the disc (xc, yc, r) inside [x0, x1] x [y0, y1].
inline double disc_rectangle_overlap(double xc, double yc, double r, double x0, double x1, double y0, double y1) {
  using disc_overlap_detail::quadrant;
  const double a0 = x0 - xc, a1 = x1 - xc, b0 = y0 - yc, b1 = y1 - yc;
  return std::max(0.0, quadrant(a0, b0, r) - quadrant(a1, b0, r) - quadrant(a0, b1, r) + quadrant(a1, b1, r));
}

}  // namespace silo
