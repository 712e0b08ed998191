// Rolling resistance at the scale of a heap: a column of discs with the tangential spring,
// released on a floor, slumps into a heap whose angle of repose rises with the rolling friction
// mu_r. Without rolling resistance, discs roll off one another and the heap is low; with it, the
// contacts carry torques and the slope stands steeper.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <doctest/doctest.h>

#include "src/core/random.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;
using namespace silo::test;

namespace {

// The heap's slope, in degrees: on each side of the summit, the straight line fitted (least
// squares) to the surface h(x) (the highest grain top in each column of width 1) between 20% and
// 80% of the summit's height; the two sides averaged.
double repose_angle(const GrainState& s) {
  std::vector<double> h(80, 0.0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int k = static_cast<int>(std::floor(s.x[i] + 40));
    if (k >= 0 && k < 80) h[k] = std::max(h[k], s.y[i] + s.radius[i]);
  }
  const auto summit = static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
  const double top = h[summit];
  double angle = 0;
  for (const int side : {-1, 1}) {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int k = summit; k >= 0 && k < 80; k += side) {
      if (h[k] < 0.2 * top || h[k] > 0.8 * top) continue;
      const double x = k + 0.5;
      n += 1, sx += x, sy += h[k], sxx += x * x, sxy += x * h[k];
    }
    REQUIRE(n >= 3);
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    angle += std::atan(std::fabs(slope)) * 180 / std::numbers::pi / 2;
  }
  return angle;
}

// A column 20 wide and 16 rows high of discs of diameter 0.9 to 1.1, settled between two walls on a
// floor, then released: the heap after 15 time units.
double heap_angle(double rolling_friction) {
  ContactParams p;
  p.stiffness = 1e5, p.restitution = 0.5, p.friction = 0.5;
  p.tangential = TangentialModel::spring, p.tangential_stiffness = 2.0 / 7.0 * p.stiffness;
  p.rolling = RollingModel::sds, p.rolling_stiffness = 2e4, p.rolling_damping = 20, p.rolling_friction = rolling_friction;
  Rng rng(11);
  std::vector<Disc> discs;
  for (int row = 0; row < 16; ++row)
    for (int col = 0; col < 17; ++col) {
      const double x = -9.3 + 1.12 * col + (row % 2) * 0.56, y = 0.6 + 1.0 * row;
      discs.push_back({x, y, 0, 0, 0, 0.5 * (1 + 0.1 * rng.uniform(-1, 1))});
    }
  const WallSegment floor{{-40, 0}, {40, 0}};
  const std::vector<WallSegment> column = {floor, {{-10, 0}, {-10, 60}}, {{10, 0}, {10, 60}}};
  Effects e;
  NativeBackend b(grains(discs), BackendConfig{p, p, 1.0, 1e-4, e, {}}, column, nullptr);
  b.advance(30000);
  b.set_walls({floor});
  b.advance(150000);
  return repose_angle(b.state());
}

}  // namespace

TEST_CASE("a_heaps_angle_of_repose_rises_with_the_rolling_friction") {
  const double none = heap_angle(0), some = heap_angle(0.1), much = heap_angle(0.4);
  MESSAGE("angle of repose: mu_r = 0: ", none, " deg, 0.1: ", some, " deg, 0.4: ", much, " deg");
  CHECK(none < 12);  // discs free to roll make a low heap
  CHECK(some > none + 3);
  CHECK(much > some + 3);
}

TEST_SUITE_END();
