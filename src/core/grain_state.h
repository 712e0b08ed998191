#pragma once
// The authoritative state of the grains, structure of arrays, double precision.
// Every backend advances one of these; sampling and the scene events read and write it.
#include <cstdint>
#include <numbers>
#include <vector>

namespace silo {

struct GrainState {
  std::vector<double> x, y;     // centre
  std::vector<double> vx, vy;   // velocity
  std::vector<double> omega;    // angular velocity (counter-clockwise positive)
  std::vector<double> radius;
  std::vector<double> mass;     // rho pi r^2
  std::vector<std::uint32_t> id;  // stable through reordering and reinsertion

  std::size_t size() const { return x.size(); }

  // n grains, all fields zero. (assign, not resize: g++ 12 at -O3 warns falsely,
  // -Wstringop-overflow, on resize of an empty vector.)
  void reset(std::size_t n) {
    for (auto* v : {&x, &y, &vx, &vy, &omega, &radius, &mass}) v->assign(n, 0.0);
    id.assign(n, 0);
  }
};

// Disc mass, 2D: m = rho pi r^2 (the moment of inertia is m r^2 / 2).
inline double disc_mass(double density, double radius) { return density * std::numbers::pi * radius * radius; }

// Kinetic energy, translation and rotation: sum m v^2 / 2 + (m r^2 / 2) omega^2 / 2.
inline double kinetic_energy(const GrainState& s) {
  double e = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    e += s.mass[i] * (0.5 * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + 0.25 * s.radius[i] * s.radius[i] * s.omega[i] * s.omega[i]);
  return e;
}

// Gravitational energy sum m g y (zero at the base).
inline double gravitational_energy(const GrainState& s, double gravity) {
  double e = 0;
  for (std::size_t i = 0; i < s.size(); ++i) e += s.mass[i] * gravity * s.y[i];
  return e;
}

}  // namespace silo
