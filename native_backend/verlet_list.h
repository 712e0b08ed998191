#pragma once
// Verlet list over the cell list: the candidate pairs within 2 r_max + skin, kept until some
// grain has moved more than skin / 2 since they were listed (then no pair can have come within
// reach unlisted), or the state was changed from outside. Grains reordered in its cell order
// keep it, renamed (renumber_in_cell_order).
// Between rebuilds a step visits only the listed pairs (about 3 per grain in a dense packing,
// against about 6 in the cell stencil) and builds nothing.
//
// The list is a deterministic function of the positions it was built from and the grain order,
// so a checkpoint saves those reference positions and a resumed run rebuilds the identical list:
// it takes exactly the steps an uninterrupted run takes, bit for bit.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include <omp.h>

#include "native_backend/cell_list.h"
#include "src/core/checkpoint.h"
#include "src/core/lane_extremes.h"
#include "src/core/parallel_for.h"

namespace silo {

class VerletList {
 public:
  static constexpr const char* kName = "native";
  static constexpr std::size_t kEdgeBlock = 1024;  // put_edges_last's blocks: the force loop's (SoftSphereBackend::kPairBlock)
  // In d: the fastest of the skins tried on the paper silo (a thinner skin rebuilds more often).
  static constexpr double kSkin = 0.2;

  // Same signature as CellList::build; rebuilds only when needed. `moved`: whether some grain has
  // moved more than skin / 2, where the caller already knows (a step that drifts the grains and
  // checks them with largest_displacement2 while they are in cache); -1: check here.
  // Without `moved`, the check is exact and sets displacement_bound() to the largest displacement.
  void build(const double* x, const double* y, std::size_t n, double cell_size, double x_min, double x_max, int moved = -1) {
    if (!valid_ || n != ref_x_.size() || cell_size != cell_size_ || x_min != x_min_ || x_max != x_max_ ||
        (moved < 0 ? moved_too_far(x, y, n) : moved > 0))
      rebuild(x, y, n, cell_size, x_min, x_max);
  }

  // An upper bound on every grain's distance from where the list was built: zero at a rebuild,
  // exact after build()'s own check, unknown (infinite) after load() or forget_bound(). A step
  // that drifts the grains adds the farthest any grain drifted (drifted()); a grain moved from
  // outside raises it to its distance (displaced()). While the bound plus this step's drift stays
  // below kCheckFrom, no grain can be skin / 2 away, and the displacement check, which reads the
  // reference positions from memory, is skipped: the list is rebuilt at exactly the steps the
  // check would rebuild it. The margin to skin / 2 is far beyond the rounding of the drifts
  // (below 1e-12 d a step in a silo 1e4 d wide).
  static constexpr double kCheckFrom = 0.9 * (kSkin / 2);
  double displacement_bound() const { return bound_; }
  void drifted(double farthest) { bound_ += farthest; }
  void displaced(double distance2) { bound_ = std::max(bound_, std::sqrt(distance2)); }
  void forget_bound() { bound_ = kUnknown; }

  // The largest squared displacement of the grains [i0, i1) since the list was built, and the
  // bound above which the list must be rebuilt. Four grains an iteration (src/core/lane_extremes.h),
  // without an early exit: nearly every step every grain has to be visited anyway.
  static constexpr double kMoveLimit2 = (kSkin / 2) * (kSkin / 2);
  double largest_displacement2(const double* x, const double* y, std::size_t i0, std::size_t i1) const {
    return largest_square_sum(x, y, i0, i1, ref_x_.data(), ref_y_.data());
  }

  template <class F>
  void for_each_candidate_pair(F&& f) const {
    for (const auto& [i, j] : pairs_) f(i, j);
  }

  // The listed pairs, in the order for_each_candidate_pair visits them.
  const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs() const { return pairs_; }

  // The threads of the exact displacement check (the list itself is the same on any number).
  void set_threads(int threads) { threads_ = threads; }
  // The first and last pair index of each grain (first > last: the grain has no pairs), on any
  // number of threads.
  const std::vector<std::uint32_t>& first_pair() const { return first_pair_; }
  const std::vector<std::uint32_t>& last_pair() const { return last_pair_; }

  // The grains near a box: the cells hold the grains where they were at the last rebuild, at most
  // skin / 2 from where they are now.
  template <class F>
  void for_each_grain_near(double x0, double x1, double y0, double y1, F&& f) const {
    const double h = kSkin / 2;
    cells_.for_each_grain_near(x0 - h, x1 + h, y0 - h, y1 + h, f);
  }

  const std::vector<std::uint32_t>& cell_order() const { return cells_.cell_order(); }
  void invalidate() { valid_ = false; }  // the grains were moved from outside
  // The grains were renumbered in the cell order of the last build (grain k is the one that was
  // cell_order()[k]): the same list, its grains renamed, instead of a new one (the paper silo
  // rebuilt 1.4 times per 100 steps with a rebuild at every reordering, 1.0 times without). It is, pair for pair, the list
  // a rebuild from the reference positions in the new order gives: the same cells, each holding
  // its grains in the same order (now by index), so a resumed run (load) rebuilds exactly it.
  // `scratch`: a buffer for the reference positions (the caller's, for the grains' reordering).
  void renumber_in_cell_order(std::vector<double>& scratch) {
    const std::vector<std::uint32_t>& order = cells_.cell_order();
    const std::size_t n = order.size();
    renamed_.resize(n);
    for (std::size_t k = 0; k < n; ++k) renamed_[order[k]] = static_cast<std::uint32_t>(k);
    const std::uint32_t* to = renamed_.data();
    auto* pair = pairs_.data();
    parallel_for(threads_, pairs_.size(), [&](std::size_t p0, std::size_t p1) {
      for (std::size_t p = p0; p < p1; ++p) pair[p] = {to[pair[p].first], to[pair[p].second]};
    });
    auto permute = [&](auto& v, auto& buffer) {
      buffer.resize(n);
      for (std::size_t k = 0; k < n; ++k) buffer[k] = v[order[k]];
      v.swap(buffer);
    };
    // renamed_ is free again: the buffer for the pair indices (and swapped with them, so as big).
    permute(first_pair_, renamed_), permute(last_pair_, renamed_);
    permute(ref_x_, scratch), permute(ref_y_, scratch);
    cells_.renumber_in_cell_order();
    in_cell_order_ = true;
    ++renumbers_;
  }
  // Whether grain k is the k-th in the cell order of the last build, for every k (then there is
  // nothing to reorder).
  bool in_cell_order() const { return in_cell_order_; }
  // The cell numbering's strips (CellList::set_strip, tests); the next build lists anew.
  void set_strip(int cells) { cells_.set_strip(cells), valid_ = false; }
  const CellList& cells() const { return cells_; }

  // The reference positions (and grid) the list was built from, for an exact resume.
  void save(CheckpointWriter& w) const {
    w.i64(valid_ ? 1 : 0);
    w.doubles(ref_x_), w.doubles(ref_y_);
    w.f64(cell_size_), w.f64(x_min_), w.f64(x_max_);
  }
  void load(CheckpointReader& r) {
    valid_ = r.i64() != 0;
    ref_x_ = r.doubles(), ref_y_ = r.doubles();
    cell_size_ = r.f64(), x_min_ = r.f64(), x_max_ = r.f64();
    if (valid_) rebuild(ref_x_.data(), ref_y_.data(), ref_x_.size(), cell_size_, x_min_, x_max_);
    forget_bound();  // the grains are not where the list was built
  }

  std::size_t memory_bytes() const {
    std::size_t piece_bytes = 0;
    for (const auto& piece : pieces_) piece_bytes += piece.capacity() * sizeof(piece[0]);
    return cells_.memory_bytes() + piece_bytes + (pairs_.capacity() + edge_scratch_.capacity()) * sizeof(pairs_[0]) +
           (ref_x_.capacity() + ref_y_.capacity()) * sizeof(double) +
           (first_pair_.capacity() + last_pair_.capacity() + renamed_.capacity()) * sizeof(std::uint32_t);
  }
  std::size_t pair_count() const { return pairs_.size(); }
  const double* reference_x() const { return ref_x_.data(); }  // where the grains were at the rebuild
  const double* reference_y() const { return ref_y_.data(); }
  long rebuilds() const { return rebuilds_; }
  // Changes with every rebuild and every renumbering: what was derived from the list's grain
  // indices (the walls' candidates, the threads' owners, the fused step's runs) is stale.
  long version() const { return rebuilds_ + renumbers_; }

 private:
  // The exact check; it also sets the bound to the largest displacement.
  bool moved_too_far(const double* x, const double* y, std::size_t n) {
    std::atomic<double> largest2{0};
    parallel_for(threads_, n, [&](std::size_t begin, std::size_t end) {
      const double mine = largest_displacement2(x, y, begin, end);
      for (double seen = largest2.load(); mine > seen && !largest2.compare_exchange_weak(seen, mine);) {}
    });
    bound_ = std::sqrt(largest2.load());
    return largest2.load() > kMoveLimit2;
  }

  void rebuild(const double* x, const double* y, std::size_t n, double cell_size, double x_min, double x_max) {
    // Cells one listing range wide: every pair within it is in neighbouring cells.
    const double range = cell_size + kSkin;
    cells_.build(x, y, n, range, x_min, x_max);
    const double range2 = range * range;
    // The cells cut among the threads by grains; each lists its cells' pairs, and the pieces are
    // joined in cell order: the list is the same, pair for pair, on any number of threads.
    // A pair is written, and kept only if in range: no branch to mispredict.
    auto list_cells = [&](std::size_t c0, std::size_t c1, std::vector<std::pair<std::uint32_t, std::uint32_t>>& out) {
      std::size_t k = 0;
      cells_.for_each_candidate_pair_in_cells(c0, c1, [&](std::uint32_t i, std::uint32_t j) {
        if (k == out.size()) out.resize(out.size() + out.size() / 4 + 1024);
        const double dx = x[j] - x[i], dy = y[j] - y[i];
        out[k] = {i, j};
        k += dx * dx + dy * dy < range2;
      });
      return k;
    };
    if (!worth_threads(threads_, n)) {
      pairs_.resize(list_cells(0, cells_.cells(), pairs_));
    } else {
      pieces_.resize(static_cast<std::size_t>(threads_));
      std::vector<std::size_t>& count = piece_count_;
      count.assign(pieces_.size() + 1, 0);
#pragma omp parallel num_threads(threads_)
      {
        const auto t = static_cast<std::size_t>(omp_get_thread_num()), team = static_cast<std::size_t>(omp_get_num_threads());
        const std::size_t c0 = t == 0 ? 0 : cells_.cell_with_grains_below(piece_begin(n, t, team));
        const std::size_t c1 = t + 1 == team ? cells_.cells() : cells_.cell_with_grains_below(piece_begin(n, t + 1, team));
        count[t + 1] = list_cells(c0, std::max(c0, c1), pieces_[t]);
#pragma omp barrier
#pragma omp single
        {
          for (std::size_t k = 0; k < team; ++k) count[k + 1] += count[k];
          pairs_.resize(count[team]);
        }
        std::copy(pieces_[t].begin(), pieces_[t].begin() + static_cast<std::ptrdiff_t>(count[t + 1] - count[t]),
                  pairs_.begin() + static_cast<std::ptrdiff_t>(count[t]));
      }
    }
    put_edges_last();
    ref_x_.assign(x, x + n), ref_y_.assign(y, y + n);
    cell_size_ = cell_size, x_min_ = x_min, x_max_ = x_max;
    // Each grain's first and last pair: the last write of a descending and an ascending pass.
    first_pair_.assign(n, 0xffffffffu), last_pair_.assign(n, 0);
    for (std::size_t p = pairs_.size(); p-- > 0;)
      first_pair_[pairs_[p].first] = first_pair_[pairs_[p].second] = static_cast<std::uint32_t>(p);
    for (std::size_t p = 0; p < pairs_.size(); ++p)
      last_pair_[pairs_[p].first] = last_pair_[pairs_[p].second] = static_cast<std::uint32_t>(p);
    valid_ = true;
    bound_ = 0;
    ++rebuilds_;
    const std::vector<std::uint32_t>& order = cells_.cell_order();
    in_cell_order_ = true;
    for (std::size_t k = 0; k < n && in_cell_order_; ++k) in_cell_order_ = order[k] == k;
  }

  // In each block of kEdgeBlock listed pairs, those across a strip's edge (cell_list.h) go last,
  // in order. Each names a grain a strip ahead, a miss to memory above the caches; together at
  // the block's end their misses overlap.
  // A grain such a pair names has its forces summed in another order than without this, but
  // the list is the same for every thread count and every loop over it: so are the bits.
  void put_edges_last() {
    if (cells_.strips() < 2) return;
    const std::size_t np = pairs_.size();
    for (std::size_t q0 = 0; q0 < np; q0 += kEdgeBlock) {
      const std::size_t q1 = std::min(np, q0 + kEdgeBlock);
      std::size_t kept = q0;
      edge_scratch_.clear();
      for (std::size_t q = q0; q < q1; ++q) {
        if (cells_.strip_of(pairs_[q].first) == cells_.strip_of(pairs_[q].second)) pairs_[kept++] = pairs_[q];
        else edge_scratch_.push_back(pairs_[q]);
      }
      std::copy(edge_scratch_.begin(), edge_scratch_.end(), pairs_.begin() + static_cast<std::ptrdiff_t>(kept));
    }
  }
  CellList cells_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edge_scratch_;
  std::vector<std::uint32_t> first_pair_, last_pair_;
  int threads_ = 1;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs_;
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> pieces_;  // each thread's cells' pairs
  std::vector<std::size_t> piece_count_;  // where each piece goes in pairs_
  std::vector<double> ref_x_, ref_y_;
  double cell_size_ = 0, x_min_ = 0, x_max_ = 0;
  static constexpr double kUnknown = 1e300;
  double bound_ = kUnknown;  // displacement_bound()
  bool valid_ = false;
  bool in_cell_order_ = false;
  long rebuilds_ = 0, renumbers_ = 0;
  std::vector<std::uint32_t> renamed_;  // renumber_in_cell_order's
};

}  // namespace silo
