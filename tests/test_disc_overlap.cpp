// The exact area-overlap kernel: a disc's area inside a rectangle, in closed form, against the
// whole disc, symmetry, a tiling that sums to the disc, and a fine point count; and the outlet's
// phi by area never exceeds 1 where Eq. (6)'s centre rule does.
#include <cmath>
#include <numbers>

#include <doctest/doctest.h>

#include "src/core/random.h"
#include "src/sim/disc_overlap.h"
#include "src/sim/outlet_profile.h"
#include "src/sim/scenario.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;

TEST_CASE("a_discs_area_inside_a_rectangle_is_exact_in_every_case") {
  const double r = 0.55, pi = std::numbers::pi;
  CHECK(disc_rectangle_overlap(0, 0, r, -1, 1, -1, 1) == doctest::Approx(pi * r * r).epsilon(1e-14));
  CHECK(disc_rectangle_overlap(0, 0, r, 0, 1, -1, 1) == doctest::Approx(pi * r * r / 2).epsilon(1e-14));
  CHECK(disc_rectangle_overlap(0, 0, r, 0, 1, 0, 1) == doctest::Approx(pi * r * r / 4).epsilon(1e-14));
  CHECK(disc_rectangle_overlap(0, 0, r, 0.6, 1, -1, 1) == 0);
  // A tiling of the plane around the disc by unit squares at an odd offset sums to the disc.
  double sum = 0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j) sum += disc_rectangle_overlap(0.31, -0.17, r, i - 0.5, i + 0.5, j - 0.5, j + 0.5);
  CHECK(sum == doctest::Approx(pi * r * r).epsilon(1e-13));
  // Random rectangles against a count of 1000 x 1000 points: within the count's own resolution.
  Rng rng(3);
  for (int k = 0; k < 20; ++k) {
    const double x0 = rng.uniform(-0.8, 0.5), x1 = x0 + rng.uniform(0.05, 1), y0 = rng.uniform(-0.8, 0.5), y1 = y0 + rng.uniform(0.05, 1);
    const int n = 1000;
    long inside = 0;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const double x = x0 + (a + 0.5) * (x1 - x0) / n, y = y0 + (b + 0.5) * (y1 - y0) / n;
        inside += x * x + y * y < r * r;
      }
    const double counted = static_cast<double>(inside) / (static_cast<double>(n) * n) * (x1 - x0) * (y1 - y0);
    CAPTURE(x0);
    CAPTURE(x1);
    CAPTURE(y0);
    CAPTURE(y1);
    CHECK(std::fabs(disc_rectangle_overlap(0, 0, r, x0, x1, y0, y1) - counted) < 2e-3 * (x1 - x0) * (y1 - y0) + 1e-5);
  }
}

TEST_CASE("the_outlets_phi_by_area_stays_below_1_where_the_centre_rule_exceeds_it") {
  // Two large discs whose centres both lie in one bin (at opposite corners, not touching): the
  // centre rule counts both whole areas there, 1.9; by area the bin holds less than its own area.
  for (const char* kernel : {"centre", "area"}) {
    const Scenario s = parse_scenario(std::string(R"({"silo": {"width": 10, "outlet": {"width": 4}}, "grains": {"count": 100},
        "sampling": {"profile_height": 3, "phi_kernel": ")") + kernel + "\"}}",
                                      "phi.json");
    const OutletProfile p(s, silo_geometry(s));
    GrainState st;
    st.reset(2);
    const double r = 0.55;
    st.x = {-2.45, -1.55}, st.y = {2.55, 3.45}, st.radius = {r, r}, st.mass = {1, 1}, st.vx = {0, 0}, st.vy = {0, 0};
    ProfileSums sums;
    sums.resize(p.bins().size());
    p.sample(st, sums);
    double phi_max = 0, total = 0;
    for (std::size_t b = 0; b < p.bins().size(); ++b) phi_max = std::max(phi_max, sums.sum_phi[b]), total += sums.sum_phi[b];
    CAPTURE(kernel);
    if (std::string(kernel) == "centre") CHECK(phi_max == doctest::Approx(2 * std::numbers::pi * r * r));
    else CHECK(phi_max < 1);
    // Both ways the row of bins, one bin high, holds no more disc area than the two discs have.
    CHECK(total <= 2 * std::numbers::pi * r * r + 1e-12);
  }
}

TEST_SUITE_END();
