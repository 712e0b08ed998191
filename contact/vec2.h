#pragma once
// A 2D vector for the contact law: just enough algebra, all inline, no allocation.
#include <cmath>

namespace silo {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

inline constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline constexpr Vec2 operator-(Vec2 a) { return {-a.x, -a.y}; }
inline constexpr Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
// z-component of a x b (torques in the plane).
inline constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
// (w z-hat) x a for a scalar angular velocity w: the velocity of a lever arm a.
inline constexpr Vec2 perp(double w, Vec2 a) { return {-w * a.y, w * a.x}; }
inline double norm(Vec2 a) { return std::sqrt(dot(a, a)); }
// c ? a : b by component: a select the compiler keeps branch-free (a whole-struct ?: is a branch).
inline constexpr Vec2 select(bool c, Vec2 a, Vec2 b) { return {c ? a.x : b.x, c ? a.y : b.y}; }

}  // namespace silo
