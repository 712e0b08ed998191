#pragma once
// Cell list for the pair search: a uniform grid of square cells at least one interaction range
// wide, rebuilt every step by a counting sort (O(N)). Pairs are visited over a half stencil
// (own cell, right, and the three cells above; at strip edges, below), so each candidate pair is
// seen exactly once.
// The cells are numbered in strips (kStrip), for locality in wide silos.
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
  // Cells are numbered strip by strip, kStrip columns wide, row by row within a strip: a grain's
  // neighbours in the row above then lie ~2 kStrip grains away in the cell order, however wide the
  // silo (row by row across a 1e6-grain silo they were ~5000 away, out of the caches). A grid at
  // most kStrip columns wide, as the paper silo's 29, is one strip: row-major order.
  // Why 128: each pair across a strip's edge reaches a grain a whole strip ahead in the order, a
  // miss to memory above the caches (about 100 ns each at 1e6 grains), so fewer edges pay; wider
  // rows fall out of L1 (1.06e6 grains in cell order, 2 MiB of L2 per core: 128 columns 6% faster
  // than 64, 256 slower; bench/scaling.sh, README "Performance").
  static constexpr int kStrip = 128;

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
      const int x0 = cx / kStrip * kStrip, width = std::min(kStrip, nx_ - x0);
      if (begin != end) {
        // Across a strip's edge every pair is listed by the strip on the left (its last column
        // takes the cell below right instead of the strip on the right taking the one above
        // left): then each grain's pairs are all listed by the time its own strip has passed its
        // row, and the fused step (native_backend/soft_sphere_backend_impl.h) completes it a row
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
      // The next cell of the numbering: along the row in the strip, then up, then the next strip.
      if (++cx == x0 + width) {
        cx = x0;
        if (++cy == ny_) cy = 0, cx = x0 + width;
      }
    }
  }

  std::size_t cells() const { return static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_); }
  // The strip of a grain's cell at the last build, and how many strips there are.
  std::uint32_t strip_of(std::uint32_t grain) const {
    return cell_[grain] / (static_cast<std::uint32_t>(kStrip) * static_cast<std::uint32_t>(ny_));
  }
  int strips() const { return (nx_ + kStrip - 1) / kStrip; }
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
    auto col = [&](double x) { return std::clamp(static_cast<int>(std::floor((x - x_min_) * inv_)), 0, nx_ - 1); };
    auto row = [&](double y) { return std::clamp(static_cast<int>(std::floor((y - y_min_) * inv_)), 0, ny_ - 1); };
    const int cx0 = col(x0), cx1 = col(x1), cy0 = row(y0), cy1 = row(y1);
    // Within one strip a row's cells are consecutive in the numbering.
    for (int s0 = cx0 / kStrip * kStrip; s0 <= cx1; s0 += kStrip) {
      const int a = std::max(cx0, s0), b = std::min(cx1, s0 + kStrip - 1);
      for (int cy = cy0; cy <= cy1; ++cy)
        for (std::uint32_t k = start_[index(a, cy)], e = start_[index(b, cy) + 1]; k < e; ++k) f(sorted_[k]);
    }
  }

  // Grain indices in cell order (strip by strip, row by row): a good memory order for the grains.
  const std::vector<std::uint32_t>& cell_order() const { return sorted_; }

 private:
  // The number of cell (cx, cy): strips before it, rows below it in its strip, columns left of it.
  int index(int cx, int cy) const {
    const int x0 = cx / kStrip * kStrip, width = std::min(kStrip, nx_ - x0);
    return x0 * ny_ + cy * width + (cx - x0);
  }
  void cell_xy(std::size_t c, int& cx, int& cy) const {
    const int x0 = static_cast<int>(c / (static_cast<std::size_t>(kStrip) * static_cast<std::size_t>(ny_))) * kStrip;
    const int width = std::min(kStrip, nx_ - x0);
    const int local = static_cast<int>(c - static_cast<std::size_t>(x0) * static_cast<std::size_t>(ny_));
    cy = local / width, cx = x0 + local % width;
  }

  int nx_ = 0, ny_ = 0;

  double x_min_ = 0, y_min_ = 0, inv_ = 1;  // the grid of the last build()
  std::vector<std::uint32_t> start_;   // size cells + 1
  std::vector<std::uint32_t> sorted_;  // grain indices grouped by cell
  std::vector<std::uint32_t> cell_;    // cell of each grain
  std::vector<std::uint32_t> scratch_; // insertion cursor per cell
};

}  // namespace silo
