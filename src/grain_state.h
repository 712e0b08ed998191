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

}  // namespace silo
