#pragma once
// Cell list for the pair search: a uniform grid of square cells at least one interaction range
// wide, rebuilt every step by a counting sort (O(N)). Pairs are visited over a half stencil
// (own cell, right, and the three cells above), so each candidate pair is seen exactly once.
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

  // cell_size >= largest interaction distance (2 r_max).
  void build(const double* x, const double* y, std::size_t n, double cell_size, double x_min, double x_max);

  // Calls f(i, j) for every candidate pair (i != j) in neighbouring cells, each pair once.
  template <class F>
  void for_each_candidate_pair(F&& f) const {
    for_each_candidate_pair_in_rows(0, ny_, f);
  }

  // The same for the pairs whose first grain lies in rows [cy0, cy1): the rows in order make up
  // for_each_candidate_pair's sequence.
  template <class F>
  void for_each_candidate_pair_in_rows(int cy0, int cy1, F&& f) const {
    for (int cy = cy0; cy < cy1; ++cy) {
      for (int cx = 0; cx < nx_; ++cx) {
        const int c = cy * nx_ + cx;
        const std::uint32_t begin = start_[c], end = start_[c + 1];
        if (begin == end) continue;
        const int neigh[4] = {cx + 1 < nx_ ? c + 1 : -1,
                              cy + 1 < ny_ && cx > 0 ? c + nx_ - 1 : -1,
                              cy + 1 < ny_ ? c + nx_ : -1,
                              cy + 1 < ny_ && cx + 1 < nx_ ? c + nx_ + 1 : -1};
        for (std::uint32_t a = begin; a < end; ++a) {
          const std::uint32_t i = sorted_[a];
          for (std::uint32_t b = a + 1; b < end; ++b) f(i, sorted_[b]);
          for (int nc : neigh) {
            if (nc < 0) continue;
            for (std::uint32_t b = start_[nc], e = start_[nc + 1]; b < e; ++b) f(i, sorted_[b]);
          }
        }
      }
    }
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
    auto col = [&](double x) { return std::clamp(static_cast<int>(std::floor((x - x_min_) * inv_)), 0, nx_ - 1); };
    auto row = [&](double y) { return std::clamp(static_cast<int>(std::floor((y - y_min_) * inv_)), 0, ny_ - 1); };
    const int cx0 = col(x0), cx1 = col(x1), cy0 = row(y0), cy1 = row(y1);
    for (int cy = cy0; cy <= cy1; ++cy)
      for (std::uint32_t a = start_[cy * nx_ + cx0], e = start_[cy * nx_ + cx1 + 1]; a < e; ++a) f(sorted_[a]);
  }

  int rows() const { return ny_; }
  // The first row at or above which `grains` grains of the cell order lie (rows() if none is).
  int row_with_grains_below(std::size_t grains) const {
    int lo = 0, hi = ny_;  // start_[cy * nx_]: the grains below row cy, non-decreasing in cy
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (start_[static_cast<std::size_t>(mid) * static_cast<std::size_t>(nx_)] < grains) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }

  // Grain indices in cell order (row by row): a good memory order for the grains.
  const std::vector<std::uint32_t>& cell_order() const { return sorted_; }

 private:
  int nx_ = 0, ny_ = 0;
  double x_min_ = 0, y_min_ = 0, inv_ = 1;  // the grid of the last build()
  std::vector<std::uint32_t> start_;   // size cells + 1
  std::vector<std::uint32_t> sorted_;  // grain indices grouped by cell
  std::vector<std::uint32_t> cell_;    // cell of each grain
  std::vector<std::uint32_t> scratch_; // insertion cursor per cell
};

}  // namespace silo
