// The scene's events (src/core/scene_events.h) are found by a scan that passes over whole blocks of
// grains in which none can need handling. A crossing must be seen wherever it falls and however
// small it is: one grain in a block, a crossing by 3e-9 d, a grain at either end of the state.
#include <doctest/doctest.h>

#include "src/core/scene_events.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

SiloGeometry silo_40_wide() {
  SiloGeometry g;
  g.width = 40, g.outlet_left = -5, g.outlet_right = 5;
  return g;
}

// n grains at rest inside the silo, far from every boundary.
GrainState resting(std::size_t n) {
  GrainState s;
  s.reset(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.x[i] = -15 + static_cast<double>(i % 30), s.y[i] = 5 + static_cast<double>(i / 30);
    s.vx[i] = s.vy[i] = s.omega[i] = 0;
    s.radius[i] = 0.5, s.mass[i] = 0.785, s.id[i] = static_cast<std::uint32_t>(i);
  }
  return s;
}

void place(GrainState& s, std::size_t i, double x, double y, double vx, double vy) {
  s.x[i] = x, s.y[i] = y, s.vx[i] = vx, s.vy[i] = vy;
}

}  // namespace

TEST_CASE("scene_events_see_every_crossing_however_small_and_wherever_it_falls") {
  constexpr double dt = 1e-4;  // the drift that brought the grains here was dt v
  for (const int threads : {1, 2}) {
    CAPTURE(threads);
    GrainState s = resting(3000);
    place(s, 0, 1, -1e-6, 0, -1);             // out through the outlet (y_old = +9.9e-5)
    place(s, 700, -4.9, -1e-9, 0, -0.5);      // ... by 1e-9, at its left corner
    place(s, 1300, 0, 1e-9, 0, 1);            // back in through the outlet, upwards
    place(s, 1024, 10, -2e-5, 0, -0.5);       // through the base beside the outlet: lost
    place(s, 1999, -20 - 1e-7, 10, -0.01, 0); // through the left wall: lost
    place(s, 2500, 20 + 3e-9, 30, 1e-4, 0);   // through the right wall by 3e-9: lost
    place(s, 2999, 3, -20.5, 0, -5);          // below the reinsertion level: reinserted
    place(s, 2200, 20 - 1e-7, 12, 1e-4, 0);   // at the right wall, not through it: nothing
    place(s, 2201, 7, 1e-7, 0, -1e-4);        // just above the base, not through it: nothing
    SceneEvents events(silo_40_wide(), 20, dt, 1, 7);
    events.set_threads(threads);
    events.after_drift(s);
    CHECK(events.discharged == 1);  // two out, one back in
    CHECK(events.lost == 3);
    CHECK(events.first_loss.grain == 1024);
    CHECK(events.first_loss.through == "the base");
    CHECK(events.reinserted == 1);
    CHECK(s.y[2999] > 0);  // on top again
  }
}

TEST_SUITE_END();
