// Coarse-graining on hand-built configurations with known answers: the outlet profile's bins
// (including the boundary bins, whose windows are shifted inside the silo), the Heaviside field
// (bin means and disc areas), and the Lucy kernel, whose field of a uniform packing is that
// packing's solid fraction (it integrates to one).
#include <cmath>
#include <numbers>

#include <doctest/doctest.h>

#include "src/sim/coarse_graining.h"
#include "src/sim/outlet_profile.h"
#include "src/sim/scenario.h"
#include "src/core/silo_geometry.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

double disc_area(double r) { return std::numbers::pi * r * r; }

std::size_t bin_at(const OutletProfile& p, double x) {
  for (std::size_t b = 0; b < p.bins().size(); ++b)
    if (std::fabs(p.bins()[b].x - x) < 1e-9) return b;
  FAIL("no bin centred at " << x);
  return 0;
}

}  // namespace

TEST_CASE("outlet_profile_bins_count_the_right_grains_and_boundary_bins_keep_their_area_inside") {
  // W = 12, D = 4, e = 0: bin centres at the outlet corners -2 + k, so one sits on the left wall
  // (x = -6), and its window [-6, -5] is shifted inside the silo; beside the outlet the base is a
  // boundary and the windows span y in [0, 1]; over the outlet, [-0.5, 0.5].
  const Scenario s = parse_scenario("{}", "cg.json", {"silo.width=12", "silo.outlet.width=4", "grains.count=10"});
  const SiloGeometry g = silo_geometry(s);
  const OutletProfile p(s, g);
  const std::size_t wall = bin_at(p, -6), centre = bin_at(p, 0), side = bin_at(p, 3);
  CHECK(p.bins()[wall].x_lo == -6);
  CHECK(p.bins()[wall].x_hi == -5);
  CHECK(p.bins()[side].y_lo == 0);
  CHECK(p.bins()[centre].y_lo == -0.5);
  for (const auto& b : p.bins()) CHECK((b.x_hi - b.x_lo) * (b.y_hi - b.y_lo) == doctest::Approx(1.0));

  const GrainState st = test::grains({{-5.8, 0.7, 0, -1, 0, 0.5},    // wall bin (only in its shifted window)
                                      {0.2, -0.3, 0, -2, 0, 0.45},   // centre bin, below the base line
                                      {-0.3, 0.2, 0, -4, 0, 0.55},   // centre bin
                                      {0.0, 0.7, 0, -9, 0, 0.5},     // above the centre bin's window
                                      {3.0, 0.8, 0, -0.5, 0, 0.5},   // beside the outlet, window [0, 1]
                                      {3.0, -0.2, 0, -7, 0, 0.5}});  // below the base beside the outlet: no bin
  ProfileSums sums;
  sums.resize(p.bins().size());
  p.sample(st, sums);
  CHECK(sums.count[wall] == 1);
  CHECK(sums.sum_vy[wall] == -1);
  CHECK(sums.sum_phi[wall] == doctest::Approx(disc_area(0.5)));
  CHECK(sums.count[centre] == 2);
  CHECK(sums.sum_vy[centre] / sums.count[centre] == doctest::Approx(-3));
  CHECK(sums.sum_phi[centre] == doctest::Approx(disc_area(0.45) + disc_area(0.55)));
  CHECK(sums.count[side] == 1);
  CHECK(sums.sum_vy[side] == -0.5);
  double counted = 0;
  for (double c : sums.count) counted += c;
  CHECK(counted == 4);
}

TEST_CASE("heaviside_field_bins_hold_the_mean_velocity_and_the_disc_area_of_their_grains") {
  FieldGrid g;
  g.x0 = -2, g.y0 = 0, g.w = 1, g.nx = 4, g.ny = 3;
  const GrainState st = test::grains({{-1.7, 0.2, 1, -1, 0, 0.4}, {-1.2, 0.9, 3, -3, 0, 0.5},  // bin (0, 0)
                                      {1.5, 2.5, 0, -5, 0, 0.5},                               // bin (3, 2)
                                      {5.0, 1.0, 9, 9, 0, 0.5}});                              // outside the grid
  FieldSums sums;
  sums.resize(g.size());
  sample_field(g, HeavisideKernel{1}, st, sums);
  CHECK(sums.sum_wvx[0] / sums.sum_w[0] == doctest::Approx(2));
  CHECK(sums.sum_wvy[0] / sums.sum_w[0] == doctest::Approx(-2));
  CHECK(sums.sum_phi[0] == doctest::Approx(disc_area(0.4) + disc_area(0.5)));
  const std::size_t top_right = 2 * 4 + 3;
  CHECK(sums.sum_wvy[top_right] / sums.sum_w[top_right] == doctest::Approx(-5));
  CHECK(sums.sum_phi[top_right] == doctest::Approx(disc_area(0.5)));
  double phi_total = 0;
  for (double v : sums.sum_phi) phi_total += v;
  CHECK(phi_total == doctest::Approx(disc_area(0.4) + 2 * disc_area(0.5)));  // the grain outside counts nowhere
}

TEST_CASE("lucy_field_of_a_uniform_packing_is_its_solid_fraction") {
  // Discs of radius 0.02 on a square lattice of spacing 0.1: phi = pi 0.02^2 / 0.01 everywhere.
  GrainState st;
  std::vector<test::Disc> discs;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 200; ++j) discs.push_back({-10 + 0.1 * i + 0.05, 0.1 * j + 0.05, 0.5, -1.5, 0, 0.02});
  st = test::grains(discs);
  FieldGrid g;
  g.x0 = -10, g.y0 = 0, g.w = 1, g.nx = 20, g.ny = 20;
  FieldSums sums;
  sums.resize(g.size());
  sample_field(g, LucyKernel{2}, st, sums);
  const double phi = disc_area(0.02) / 0.01;
  const std::size_t inner = 10 * 20 + 10;  // far from the packing's edges
  CHECK(sums.sum_phi[inner] == doctest::Approx(phi).epsilon(1e-3));
  CHECK(sums.sum_wvx[inner] / sums.sum_w[inner] == doctest::Approx(0.5));
  CHECK(sums.sum_wvy[inner] / sums.sum_w[inner] == doctest::Approx(-1.5));
}

TEST_CASE("eq5_per_snapshot_mean_and_the_pooled_mean_differ_when_a_bin_holds_unequal_numbers_of_grains") {
  // One grain at v_y = -1 in the first snapshot, three at v_y = -3 in the second, none in the
  // third: the paper's Eq. (5) averages the snapshots' means, (-1 - 3) / 2 = -2, over the two
  // snapshots that hold grains; pooling all grain-samples gives (-1 - 9) / 4 = -2.5.
  const Scenario s = parse_scenario("{}", "cg.json", {"silo.width=12", "silo.outlet.width=4", "grains.count=10"});
  const OutletProfile p(s, silo_geometry(s));
  const std::size_t centre = bin_at(p, 0);
  ProfileSums sums;
  sums.resize(p.bins().size());
  p.sample(test::grains({{0.1, 0.1, 0, -1, 0, 0.5}}), sums);
  p.sample(test::grains({{0.1, 0.1, 0, -3, 0, 0.5}, {-0.2, 0.0, 0, -3, 0, 0.5}, {0.3, -0.2, 0, -3, 0, 0.5}}), sums);
  p.sample(test::grains({{5.0, 3.0, 0, -5, 0, 0.5}}), sums);
  CHECK(sums.occupied[centre] == 2);
  CHECK(sums.sum_mean_vy[centre] / sums.occupied[centre] == doctest::Approx(-2));
  CHECK(sums.sum_vy[centre] / sums.count[centre] == doctest::Approx(-2.5));
  CHECK(sums.snapshots == 3);
}

TEST_SUITE_END();
