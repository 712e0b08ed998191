#pragma once
// Cell list for the pair search: a uniform grid of square cells at least one interaction range
// wide, rebuilt every step by a counting sort (O(N)). Pairs are visited over a half stencil
// (own cell, right, and the three cells above; at strip edges, below), so each candidate pair is
// seen exactly once.
// The cells are numbered along the grid's shorter side first, in strips (kStrip), for locality.
// The grid spans whatever y range the grains occupy; x spans the given range (grains beyond it
// are clamped into the border cells, which keeps the search exact).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace silo {

class CellList {
 public:
  static constexpr const char* kName = "native";  // the backend that finds its pairs here
  // Cells are numbered row by row across a grid at least as tall as wide, and column by column up
  // a wider one (transposed(): then "row" below means a column of the grid, and "column" a row),
  // so a row is the grid's shorter side, and a grain's neighbours in the next row lie about one
  // row's grains away in the cell order. Where even the shorter side is longer than kStrip cells,
  // its rows are cut into strips of kStrip cells, numbered strip by strip.
  // Why 1024: two steps a sweep over memory (soft_sphere_backend_impl.h) pay where the second
  // wave runs a row or so behind the first in L2, and not across a strip's edge (a pair across it
  // names a grain a strip ahead, and the second wave would wait a strip behind); with one step a
  // sweep, wider strips cost nothing (docs/PERFORMANCE.md).
  static constexpr int kStrip = 1024;

  // cell_size >= largest interaction distance (2 r_max).
  void build(const double* x, const double* y, std::size_t n, double cell_size, double x_min, double x_max);

  // Calls f(i, j) for every candidate pair (i != j) in neighbouring cells, each pair once.
  template <class F>
  void for_each_candidate_pair(F&& f) const {
    for_each_candidate_pair_in_cells(0, cells(), f);
  }

  // The same for the pairs whose first grain lies in cells [c0, c1) of the numbering: cell
  // ranges in order make up for_each_candidate_pair's sequence.
  template <class F>
  void for_each_candidate_pair_in_cells(std::size_t c0, std::size_t c1, F&& f) const {
    if (c0 >= c1) return;
    int cx = 0, cy = 0;
    cell_xy(c0, cx, cy);
    for (std::size_t c = c0; c < c1; ++c) {
      const std::uint32_t begin = start_[c], end = start_[c + 1];
      const int x0 = cx / strip_ * strip_, width = std::min(strip_, nx_ - x0);
      if (begin != end) {
        // Across a strip's edge every pair is listed by the strip on the left (its last column
        // takes the cell below right instead of the strip on the right taking the one above
        // left): then each grain's pairs are all listed by the time its own strip has passed its
        // row, and the fused step (engine/soft_sphere_backend_impl.h) completes it a row
        // behind, not a strip.
        const bool strip_left = cx == x0, strip_right = cx == x0 + width - 1;
        const int neigh[5] = {cx + 1 < nx_ ? index(cx + 1, cy) : -1,
                              cy + 1 < ny_ && cx > 0 && !strip_left ? index(cx - 1, cy + 1) : -1,
                              cy + 1 < ny_ ? index(cx, cy + 1) : -1,
                              cy + 1 < ny_ && cx + 1 < nx_ ? index(cx + 1, cy + 1) : -1,
                              strip_right && cx + 1 < nx_ && cy > 0 ? index(cx + 1, cy - 1) : -1};
        for (std::uint32_t a = begin; a < end; ++a) {
          const std::uint32_t i = sorted_[a];
          for (std::uint32_t b = a + 1; b < end; ++b) f(i, sorted_[b]);
          for (int nc : neigh) {
            if (nc < 0) continue;
            for (std::uint32_t b = start_[nc], e = start_[nc + 1]; b < e; ++b) f(i, sorted_[b]);
          }
        }
      }
      // The next cell of the numbering: along the row in the strip, then the next row, then the next strip.
      if (++cx == x0 + width) {
        cx = x0;
        if (++cy == ny_) cy = 0, cx = x0 + width;
      }
    }
  }

  std::size_t cells() const { return static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_); }
  // The strip of a grain's cell at the last build, and how many strips there are.
  std::uint32_t strip_of(std::uint32_t grain) const {
    return cell_[grain] / (static_cast<std::uint32_t>(strip_) * static_cast<std::uint32_t>(ny_));
  }
  int strips() const { return (nx_ + strip_ - 1) / strip_; }
  // The strips' width in cells (kStrip unless set, as tests do to have strips in a small silo).
  void set_strip(int cells) { strip_ = std::max(1, cells); }
  // Whether the last build numbered the cells column by column (a grid wider than tall).
  bool transposed() const { return transposed_; }
  // The first cell of the numbering at or after which `grains` grains of the cell order lie
  // (cells() if none): where to cut the cells among threads for equal numbers of grains.
  std::size_t cell_with_grains_below(std::size_t grains) const {
    std::size_t lo = 0, hi = cells();
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (start_[mid] < grains) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }

  std::size_t memory_bytes() const {
    return (start_.capacity() + sorted_.capacity() + cell_.capacity() + scratch_.capacity()) * sizeof(std::uint32_t);
  }

  // Calls f(i) for every grain in the cells that overlap the box [x0, x1] x [y0, y1]: every grain
  // whose centre lies in the box, and some others. The box is clamped into the grid exactly as
  // build() clamps the grains, so none is missed. Each grain at most once.
  template <class F>
  void for_each_grain_near(double x0, double x1, double y0, double y1, F&& f) const {
    if (nx_ == 0) return;
    auto col = [&](double x) { return std::clamp(static_cast<int>(std::floor((x - x_min_) * inv_)), 0, columns_ - 1); };
    auto row = [&](double y) { return std::clamp(static_cast<int>(std::floor((y - y_min_) * inv_)), 0, rows_ - 1); };
    int a0 = col(x0), a1 = col(x1), b0 = row(y0), b1 = row(y1);
    if (transposed_) std::swap(a0, b0), std::swap(a1, b1);
    // Within one strip a row's cells (a column's, transposed) are consecutive in the numbering.
    for (int s0 = a0 / strip_ * strip_; s0 <= a1; s0 += strip_) {
      const int a = std::max(a0, s0), b = std::min(a1, s0 + strip_ - 1);
      for (int cb = b0; cb <= b1; ++cb)
        for (std::uint32_t k = start_[index(a, cb)], e = start_[index(b, cb) + 1]; k < e; ++k) f(sorted_[k]);
    }
  }

  // Grain indices in cell order (strip by strip, row by row): a good memory order for the grains.
  const std::vector<std::uint32_t>& cell_order() const { return sorted_; }
  // The grains were renumbered in cell order (grain k is the one that was cell_order()[k]): the
  // same cells, each holding the same grains in the same order, now numbered 0, 1, 2, ...: the
  // list a build from the same positions in the new order gives.
  void renumber_in_cell_order() {
    const std::size_t n = sorted_.size();
    scratch_.resize(n);
    for (std::size_t k = 0; k < n; ++k) scratch_[k] = cell_[sorted_[k]];
    cell_.swap(scratch_);
    for (std::size_t k = 0; k < n; ++k) sorted_[k] = static_cast<std::uint32_t>(k);
  }

 private:
  // The number of cell (cx, cy) of the numbering (the grid's (cy, cx), transposed): strips before
  // it, rows below it in its strip, columns left of it.
  int index(int cx, int cy) const {
    if (nx_ <= strip_) return cy * nx_ + cx;  // one strip (no division: the search calls this per cell and grain)
    const int x0 = cx / strip_ * strip_, width = std::min(strip_, nx_ - x0);
    return x0 * ny_ + cy * width + (cx - x0);
  }
  void cell_xy(std::size_t c, int& cx, int& cy) const {
    const int x0 = static_cast<int>(c / (static_cast<std::size_t>(strip_) * static_cast<std::size_t>(ny_))) * strip_;
    const int width = std::min(strip_, nx_ - x0);
    const int local = static_cast<int>(c - static_cast<std::size_t>(x0) * static_cast<std::size_t>(ny_));
    cy = local / width, cx = x0 + local % width;
  }

  int nx_ = 0, ny_ = 0;            // the numbering's columns and rows (the grid's rows and columns, transposed)
  int columns_ = 0, rows_ = 0;     // the grid's, along x and y
  bool transposed_ = false;
  int strip_ = kStrip;

  double x_min_ = 0, y_min_ = 0, inv_ = 1;  // the grid of the last build()
  std::vector<std::uint32_t> start_;   // size cells + 1
  std::vector<std::uint32_t> sorted_;  // grain indices grouped by cell
  std::vector<std::uint32_t> cell_;    // cell of each grain
  std::vector<std::uint32_t> scratch_; // insertion cursor per cell
};

}  // namespace silo
