#include "src/sim/filling.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace silo {

namespace {
int sites_per_row(double width, double a, int row) {
  // x from a/2 (+ a/2 on odd rows) while x <= width - a/2. A row of more sites than the largest
  // grain count (kMaxGrains) fills no more rows: capped there, so that the int holds it.
  const double sites = std::floor((width - a - (row % 2) * a / 2) / a + 1e-12) + 1;
  return static_cast<int>(std::min(sites, kMaxGrains));
}
}  // namespace

double lattice_fill_top(double width, int count, double a) {
  // Rows alternate between the even and odd site counts: O(1), whatever the count.
  const long even = std::max(1, sites_per_row(width, a, 0)), odd = std::max(1, sites_per_row(width, a, 1));
  const long pairs = count / (even + odd), rest = count % (even + odd);
  const long rows = 2 * pairs + (rest == 0 ? 0 : rest <= even ? 1 : 2);
  return a / 2 + static_cast<double>(std::max(rows, 1L) - 1) * a * std::sqrt(3.0) / 2 + a / 2;
}

GrainState fill_silo(const Scenario& s, const SiloGeometry& g, Rng& rng) {
  const double d = s.grains.diameter, p = s.grains.polydispersity;
  const double d_max = d * (1 + p);
  // Lattice spacing a little above the largest diameter (by default); each site is jittered by at
  // most half the spare gap, so two grains are never closer than d_max: no initial overlap.
  const double a = s.filling.lattice_spacing * d_max;
  const double jitter = std::max(0.0, (a - d_max) / 2);
  const double row_height = a * std::sqrt(3.0) / 2;
  const double left = -g.width / 2, right = g.width / 2;
  if (right - left < a) throw ScenarioError("silo.width (" + std::to_string(g.width) + ") is narrower than one grain");

  GrainState st;
  const auto n = static_cast<std::size_t>(s.grains.count);
  st.reset(n);
  std::size_t k = 0;
  for (int row = 0; k < n; ++row) {
    const double y = a / 2 + row * row_height;
    for (double x = left + a / 2 + (row % 2) * a / 2; x <= right - a / 2 && k < n; x += a, ++k) {
      const double phi = rng.uniform(0, 2 * std::numbers::pi), rho = jitter * rng.uniform();
      st.x[k] = x + rho * std::cos(phi);
      st.y[k] = y + rho * std::sin(phi);
      st.radius[k] = d * (1 + p * rng.uniform(-1, 1)) / 2;
      st.mass[k] = disc_mass(s.grains.density, st.radius[k]);
      st.vx[k] = 0.1 * rng.uniform(-1, 1);
      st.vy[k] = 0.1 * rng.uniform(-1, 1);
      st.omega[k] = 0;
      st.id[k] = static_cast<std::uint32_t>(k);
    }
  }
  return st;
}

}  // namespace silo
