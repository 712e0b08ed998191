#include "native_backend/cell_list.h"

#include <algorithm>
#include <cmath>

namespace silo {

void CellList::build(const double* x, const double* y, std::size_t n, double cell_size, double x_min, double x_max) {
  double y_min = 0, y_max = 0;
  if (n > 0) {
    y_min = y_max = y[0];
    for (std::size_t i = 1; i < n; ++i) y_min = std::min(y_min, y[i]), y_max = std::max(y_max, y[i]);
  }
  const double inv = 1.0 / cell_size;
  x_min_ = x_min, y_min_ = y_min, inv_ = inv;
  columns_ = std::max(1, static_cast<int>(std::ceil((x_max - x_min) * inv)));
  // A grain thrown far away (a blow-up) must not make the grid huge: cap the rows and clamp the
  // rest into the top row. Clamping preserves adjacency, so no pair is missed, only slower.
  const double rows = std::floor((y_max - y_min) * inv) + 1;
  const double max_rows = 8.0 * static_cast<double>(n) / columns_ + 64;
  rows_ = static_cast<int>(std::min(rows, max_rows));
  transposed_ = columns_ > rows_;
  nx_ = transposed_ ? rows_ : columns_, ny_ = transposed_ ? columns_ : rows_;
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  start_.assign(cells + 1, 0);
  cell_.resize(n);
  sorted_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::clamp(static_cast<int>(std::floor((x[i] - x_min) * inv)), 0, columns_ - 1);
    const int cy = std::clamp(static_cast<int>((y[i] - y_min) * inv), 0, rows_ - 1);
    cell_[i] = static_cast<std::uint32_t>(transposed_ ? index(cy, cx) : index(cx, cy));
    ++start_[cell_[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  // Stable counting sort: within a cell grains keep their index order (deterministic).
  std::vector<std::uint32_t>& fill = scratch_;
  fill.assign(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted_[fill[cell_[i]]++] = static_cast<std::uint32_t>(i);
}

}  // namespace silo
