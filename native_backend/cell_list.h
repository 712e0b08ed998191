#pragma once
// Cell list for the pair search: a uniform grid of square cells at least one interaction range
// wide, rebuilt every step by a counting sort (O(N)). Pairs are visited over a half stencil
// (own cell, right, and the three cells above), so each candidate pair is seen exactly once.
// The grid spans whatever y range the grains occupy; x spans the given range (grains beyond it
// are clamped into the border cells, which keeps the search exact).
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
    for (int cy = 0; cy < ny_; ++cy) {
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

  // Grain indices in cell order (row by row): a good memory order for the grains.
  const std::vector<std::uint32_t>& cell_order() const { return sorted_; }

 private:
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> start_;   // size cells + 1
  std::vector<std::uint32_t> sorted_;  // grain indices grouped by cell
  std::vector<std::uint32_t> cell_;    // cell of each grain
  std::vector<std::uint32_t> scratch_; // insertion cursor per cell
};

}  // namespace silo
