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

namespace {

// The obstacles' area and the hopper's missing corners, which the poured column must rise around.
double blocked_area(const Scenario& s) {
  double area = silo_geometry(s).hopper_missing_area();
  for (const auto& o : s.silo.obstacles) area += o.area();
  return area;
}

double poured_column_top(const Scenario& s) {
  const double d_max = s.largest_diameter(), mean_area = s.mean_disc_area();
  const double room = s.silo.width - d_max;
  return d_max + (s.grains.count * mean_area + blocked_area(s)) / (room * kPouredSolidFraction);
}

// Which species each grain of the filling is, in filling order, and its id: one species takes
// ids 0, 1, ...; several are shuffled over the sites (Fisher-Yates on the member's stream), each
// taking the ids of its range in turn.
struct SpeciesDraw {
  const Scenario& s;
  std::vector<std::uint8_t> order;
  std::vector<std::uint32_t> next_id;
  SpeciesDraw(const Scenario& sc, Rng& rng) : s(sc) {
    if (!s.several_species()) return;
    for (std::size_t a = 0; a < s.species.size(); ++a) {
      order.insert(order.end(), static_cast<std::size_t>(s.species[a].count), static_cast<std::uint8_t>(a));
      next_id.push_back(s.species[a].first_id);
    }
    for (std::size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[static_cast<std::size_t>(rng.uniform() * static_cast<double>(k)) % k]);
  }
  const Scenario::Species& of(std::size_t k) const { return s.species[order.empty() ? 0 : order[k]]; }
  std::uint32_t id(std::size_t k) { return order.empty() ? static_cast<std::uint32_t>(k) : next_id[order[k]]++; }
};

// Grain k's radius and mass, drawn from its species.
void draw_grain(const Scenario::Species& sp, Rng& rng, GrainState& st, std::size_t k) {
  st.radius[k] = sp.diameter * draw_diameter_ratio(sp.size_distribution, sp.polydispersity, rng) / 2;
  st.mass[k] = disc_mass(sp.density, st.radius[k]);
}

// Random sequential addition in the column [-W/2, W/2] x [0, top]: each grain at the first of its
// uniform draws that overlaps no grain placed before it (a grid of cells of the largest diameter).
void pour(const Scenario& s, const SiloGeometry& g, Rng& rng, GrainState& st) {
  const double d_max = s.largest_diameter();
  SpeciesDraw species(s, rng);
  const double left = -g.width / 2, top = poured_column_top(s);
  const int nx = std::max(1, static_cast<int>(g.width / d_max)), ny = std::max(1, static_cast<int>(top / d_max) + 1);
  const double cx = g.width / nx, cy = top / ny;  // >= d_max: neighbours lie in the 3 x 3 cells around
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nx) * ny);
  for (std::size_t k = 0; k < st.size(); ++k) {
    draw_grain(species.of(k), rng, st, k);
    const double r = st.radius[k];
    for (long attempt = 0;; ++attempt) {
      if (attempt == 1000000)
        throw ScenarioError("filling.method: poured finds no room for grain " + std::to_string(k) + " of " +
                            std::to_string(st.size()) + " after 1e6 tries");
      const double x = rng.uniform(left + r, -left - r), y = rng.uniform(r, top - r);
      const int ix = std::clamp(static_cast<int>((x - left) / cx), 0, nx - 1), iy = std::clamp(static_cast<int>(y / cy), 0, ny - 1);
      bool free = true;
      for (int jy = std::max(0, iy - 1); free && jy <= std::min(ny - 1, iy + 1); ++jy)
        for (int jx = std::max(0, ix - 1); free && jx <= std::min(nx - 1, ix + 1); ++jx)
          for (const std::uint32_t o : cells[static_cast<std::size_t>(jy) * nx + jx]) {
            const double dx = st.x[o] - x, dy = st.y[o] - y, reach = st.radius[o] + r;
            if (dx * dx + dy * dy < reach * reach) { free = false; break; }
          }
      if (!free || g.blocks(x, y, r)) continue;
      st.x[k] = x, st.y[k] = y;
      cells[static_cast<std::size_t>(iy) * nx + ix].push_back(static_cast<std::uint32_t>(k));
      break;
    }
    st.vx[k] = 0.1 * rng.uniform(-1, 1);
    st.vy[k] = 0.1 * rng.uniform(-1, 1);
    st.omega[k] = 0;
    st.id[k] = species.id(k);
  }
}

}  // namespace

double initial_fill_top(const Scenario& s) {
  if (s.filling.poured) return poured_column_top(s);
  const double a = s.filling.lattice_spacing * s.largest_diameter();
  if (s.silo.obstacles.empty() && s.silo.hopper_angle == 0) return lattice_fill_top(s.silo.width, s.grains.count, a);
  // The lattice of fill_silo, its sites near an obstacle or a hopper wall left out, counted up to the last grain.
  const SiloGeometry g = silo_geometry(s);
  const double left = -g.width / 2, right = g.width / 2;
  long k = 0;
  double y = a / 2;
  for (int row = 0; k < s.grains.count; ++row) {
    y = a / 2 + row * a * std::sqrt(3.0) / 2;
    for (double x = left + a / 2 + (row % 2) * a / 2; x <= right - a / 2 && k < s.grains.count; x += a)
      k += !g.blocks(x, y, a / 2);
  }
  return y + a / 2;
}

GrainState fill_silo(const Scenario& s, const SiloGeometry& g, Rng& rng) {
  const double d_max = s.largest_diameter();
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
  if (s.filling.poured) {
    pour(s, g, rng, st);
    return st;
  }
  SpeciesDraw species(s, rng);
  std::size_t k = 0;
  for (int row = 0; k < n; ++row) {
    const double y = a / 2 + row * row_height;
    for (double x = left + a / 2 + (row % 2) * a / 2; x <= right - a / 2 && k < n; x += a) {
      if (g.blocks(x, y, a / 2)) continue;  // a site that could touch an obstacle or a hopper wall stays empty
      const double phi = rng.uniform(0, 2 * std::numbers::pi), rho = jitter * rng.uniform();
      st.x[k] = x + rho * std::cos(phi);
      st.y[k] = y + rho * std::sin(phi);
      draw_grain(species.of(k), rng, st, k);
      st.vx[k] = 0.1 * rng.uniform(-1, 1);
      st.vy[k] = 0.1 * rng.uniform(-1, 1);
      st.omega[k] = 0;
      st.id[k] = species.id(k);
      ++k;
    }
  }
  return st;
}

}  // namespace silo
