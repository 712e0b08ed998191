// The cell list finds exactly the contacting pairs that an O(N^2) search finds (the oracle).
#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include <doctest/doctest.h>

#include "native_backend/cell_list.h"
#include "src/random.h"

using namespace silo;

namespace {

using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;

PairSet brute_force(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& r) {
  PairSet pairs;
  for (std::uint32_t i = 0; i < x.size(); ++i)
    for (std::uint32_t j = i + 1; j < x.size(); ++j)
      if (std::hypot(x[j] - x[i], y[j] - y[i]) < r[i] + r[j]) pairs.insert({i, j});
  return pairs;
}

PairSet cell_list(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& r,
                  double x_min, double x_max) {
  const double cell = 2 * *std::max_element(r.begin(), r.end());
  CellList cl;
  cl.build(x.data(), y.data(), x.size(), cell, x_min, x_max);
  PairSet pairs;
  std::size_t visits = 0;
  cl.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) {
    ++visits;
    if (std::hypot(x[j] - x[i], y[j] - y[i]) < r[i] + r[j]) {
      const auto p = std::minmax(i, j);
      CHECK(pairs.insert({p.first, p.second}).second);  // each pair visited once
    }
  });
  CHECK(visits < x.size() * x.size() / 4);  // and it is not an O(N^2) loop in disguise
  return pairs;
}

}  // namespace

TEST_CASE("cell_list_finds_exactly_the_brute_force_pairs") {
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const std::size_t n = 2000;
    std::vector<double> x(n), y(n), r(n);
    const double density = trial % 2 ? 0.6 : 0.9;  // loose and dense
    const double side = std::sqrt(n / density);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = rng.uniform(-side / 2, side / 2);
      y[i] = rng.uniform(-5, side);
      r[i] = 0.5 * (1 + 0.5 * rng.uniform(-1, 1));
    }
    // Some grains beyond the grid's x range and far above: they are clamped, not missed.
    x[0] = side;
    x[1] = side + 0.3;
    y[1] = y[0];
    y[2] = 1e5, y[3] = 1e5 + 0.5, x[3] = x[2];
    CHECK(cell_list(x, y, r, -side / 2, side / 2) == brute_force(x, y, r));
  }
}
