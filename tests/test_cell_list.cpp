// The cell list finds exactly the contacting pairs that an O(N^2) search finds (the oracle).
#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include <doctest/doctest.h>

#include "native_backend/cell_list.h"
#include "src/core/random.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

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

// The cells are numbered along the grid's shorter side: column by column up a grid wider than
// tall (transposed), row by row across a taller one. Where that side is longer than the strips
// (set small here), the numbering goes strip by strip. In either orientation, with strips, the
// search is as exact across the strips' borders as within them, every grain near a box is found
// once, the pairs cut into pieces by cells are the whole sequence in order, and the grains in cell
// order come strip by strip.
TEST_CASE("cell_list_in_strips_of_a_wide_or_a_tall_box_finds_exactly_the_brute_force_pairs_and_every_grain_near_a_box") {
  struct Box {
    const char* name;
    double x0, x1, y0, y1;
    bool transposed;
  };
  // 400 cells of 1.5 by 10, and 20 by 400: strips of 8 cells, the last narrower.
  for (const Box& box : {Box{"wide", -300, 300, -2, 12, true}, Box{"tall", -15, 15, 0, 600, false}}) {
    CAPTURE(box.name);
    Rng rng(12);
    const std::size_t n = 3000;
    std::vector<double> x(n), y(n), r(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = rng.uniform(box.x0, box.x1), y[i] = rng.uniform(box.y0, box.y1);
      r[i] = 0.375 * (1 + 0.5 * rng.uniform(-1, 1));
    }
    const double cell = 1.5;  // at least 2 r_max
    CellList cl;
    cl.set_strip(8);
    cl.build(x.data(), y.data(), n, cell, box.x0, box.x1);
    REQUIRE(cl.transposed() == box.transposed);
    REQUIRE(cl.strips() >= 2);
    PairSet pairs;
    cl.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) {
      if (std::hypot(x[j] - x[i], y[j] - y[i]) < r[i] + r[j]) {
        const auto p = std::minmax(i, j);
        CHECK(pairs.insert({p.first, p.second}).second);  // each pair visited once
      }
    });
    CHECK(pairs == brute_force(x, y, r));
    for (int trial = 0; trial < 50; ++trial) {
      CAPTURE(trial);
      const double x0 = rng.uniform(box.x0 - 10, box.x1 - 10), x1 = x0 + rng.uniform(0, (box.x1 - box.x0) / 2);
      const double y0 = rng.uniform(box.y0 - 2, box.y1 - 2), y1 = y0 + rng.uniform(0, (box.y1 - box.y0) / 2);
      std::vector<int> seen(n, 0);
      cl.for_each_grain_near(x0, x1, y0, y1, [&](std::uint32_t i) { ++seen[i]; });
      for (std::size_t i = 0; i < n; ++i) {
        CHECK(seen[i] <= 1);
        if (x[i] >= x0 && x[i] <= x1 && y[i] >= y0 && y[i] <= y1) CHECK(seen[i] == 1);
      }
    }
    // Cut at cell_with_grains_below, the pieces' pairs in order are the whole sequence.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> whole, pieces;
    cl.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) { whole.emplace_back(i, j); });
    std::size_t c0 = 0;
    for (const std::size_t grains : {std::size_t{500}, std::size_t{1200}, std::size_t{2999}, n}) {
      const std::size_t c1 = grains == n ? cl.cells() : cl.cell_with_grains_below(grains);
      cl.for_each_candidate_pair_in_cells(c0, c1, [&](std::uint32_t i, std::uint32_t j) { pieces.emplace_back(i, j); });
      c0 = c1;
    }
    CHECK(pieces == whole);
    // Grains in cell order come strip by strip: the first strip's (8 cells from the grid's low
    // side along the numbering's rows: y up the wide box, x across the tall one) first.
    const double y_min = *std::min_element(y.begin(), y.end());
    const auto& order = cl.cell_order();
    bool in_first = true;
    std::size_t first_strip = 0;
    for (const std::uint32_t i : order) {
      const bool first = box.transposed ? y[i] < y_min + 8 * cell : x[i] < box.x0 + 8 * cell;
      if (!first) {
        in_first = false;
      } else {
        CHECK(in_first);
        ++first_strip;
      }
      CHECK((cl.strip_of(i) == 0) == first);
    }
    CHECK(first_strip > 0);
  }
}

TEST_SUITE_END();
