#pragma once
// Candidate pairs from Box2D's broadphase (b2BroadPhase, a dynamic AABB tree), for the same
// soft-sphere step as the native backend: Box2D finds the pairs, our contact law resolves them,
// Box2D's solver never runs (there is no b2World).
//
// Precision: the state stays in double. Box2D stores float32, whose spacing at y = 300 is
// 3e-5 d, larger than the overlaps near the top of a settled column (~7e-6 d at k_n = 1e6):
// forces from float positions would be wrong there. So Box2D only sees each grain's AABB,
// rounded outward to float (it contains the true one), fattened by its margin b2_aabbExtension
// = 0.1 (Box2D length units = d here, as its tuning assumes bodies of size O(1)). Any two discs
// that touch have overlapping fat AABBs, so their pair is in the set; the exact distance test
// and the forces are then done in double by the caller.
//
// The pair set persists across steps: MoveProxy every step (Box2D re-inserts a proxy only
// when its AABB leaves the fat one), UpdatePairs adds the pairs of re-inserted proxies
// (deduplicated), and pairs whose fat AABBs no longer overlap are pruned.
#include <cstdint>
#include <unordered_set>
#include <utility>
#include <vector>

#include <box2d/b2_broad_phase.h>
#include <box2d/b2_dynamic_tree.h>

namespace silo {

class Box2DPairs {
 public:
  static constexpr const char* kName = "box2d";

  Box2DPairs() = default;
  Box2DPairs(const Box2DPairs&) = delete;
  Box2DPairs& operator=(const Box2DPairs&) = delete;

  // Same signature as CellList::build: every grain's AABB has half width cell_size / 2 (r_max).
  void build(const double* x, const double* y, std::size_t n, double cell_size, double x_min, double x_max);

  template <class F>
  void for_each_candidate_pair(F&& f) const {
    for (const auto& [i, j] : pairs_) f(i, j);
  }

  // Every grain (the broadphase is not asked for the grains near a wall: there are few walls).
  template <class F>
  void for_each_grain_near(double, double, double, double, F&& f) const {
    for (std::uint32_t i = 0; i < last_x_.size(); ++i) f(i);
  }

  // No reordering: the proxies' user data are grain indices.
  const std::vector<std::uint32_t>& cell_order() const { return no_order_; }

  // b2BroadPhase::UpdatePairs callback.
  void AddPair(void* a, void* b);

  std::size_t pair_count() const { return pairs_.size(); }

  // The pair set and the proxies, and Box2D's tree estimated as 2 nodes per proxy (it keeps its
  // node capacity private).
  std::size_t memory_bytes() const {
    return proxy_.capacity() * sizeof(std::int32_t) + (last_x_.capacity() + last_y_.capacity()) * sizeof(double) +
           pairs_.capacity() * sizeof(pairs_[0]) + known_.bucket_count() * sizeof(void*) +
           known_.size() * (sizeof(std::uint64_t) + 2 * sizeof(void*)) + 2 * proxy_.size() * sizeof(b2TreeNode);
  }

 private:
  void reset(const double* x, const double* y, std::size_t n);
  b2AABB box(double x, double y) const;

  b2BroadPhase broadphase_;
  std::vector<std::int32_t> proxy_;
  std::vector<double> last_x_, last_y_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs_;
  std::unordered_set<std::uint64_t> known_;
  std::vector<std::uint32_t> no_order_;
  double half_ = 0.5;
};

}  // namespace silo
