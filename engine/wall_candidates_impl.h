#pragma once
// Which grains may touch which wall segment: the grains in the cells around each segment's box.
// Part of engine/soft_sphere_backend_impl.h, which includes it after its own includes.
#include "engine/soft_sphere_backend.h"

namespace silo {

// Only grains within r_max of a segment's box can touch it: those in the cells around it.
template <class P>
template <class F>
void SoftSphereBackend<P>::for_each_grain_near_wall(std::size_t k, F&& f) const {
  const WallSegment& wall = walls_[k];
  const double reach = cell_size_ / 2 + wall.radius;
  cells_.for_each_grain_near(std::min(wall.a.x, wall.b.x) - reach, std::max(wall.a.x, wall.b.x) + reach,
                             std::min(wall.a.y, wall.b.y) - reach, std::max(wall.a.y, wall.b.y) + reach, f);
}

template <class P>
void SoftSphereBackend<P>::find_wall_candidates() {
  // The grains each wall's cells hold (within r_max of its box), sorted by grain, then wall: each
  // grain meets its walls in wall order, as walls_of visits them. The cells give a wall's grains
  // in cell order, which is grain order but for the few grains that moved cells since the last
  // reordering: each wall's keys are sorted by insertion (a few moves each), then the walls' runs
  // are merged pairwise, log2(walls) passes (a std::sort of them all took most of the 30 to 40 us
  // this took, paper silo; merging each wall into all the walls' before it copied the keys once per
  // wall, which the 80 walls between the copies of `silo bench --tile 81` make quadratic).
  std::vector<std::uint64_t>& keys = wall_keys_;
  std::vector<std::uint64_t>& merged = wall_keys_merged_;
  std::vector<std::size_t>& runs = wall_key_runs_, &next = wall_key_runs_next_;  // where each sorted run begins
  keys.clear();
  runs.assign(1, 0);
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    const std::size_t begin = keys.size();
    for_each_grain_near_wall(k, [&](std::uint32_t i) { keys.push_back(std::uint64_t{i} << 32 | k); });
    // Far from grain order (grains never reordered): a std::sort after all.
    std::size_t moves = 0;
    const std::size_t budget = 16 * (keys.size() - begin);
    for (std::size_t c = begin + 1; c < keys.size() && moves <= budget; ++c)
      for (std::size_t d = c; d > begin && keys[d - 1] > keys[d]; --d) std::swap(keys[d - 1], keys[d]), ++moves;
    if (moves > budget) std::sort(keys.begin() + static_cast<std::ptrdiff_t>(begin), keys.end());
    runs.push_back(keys.size());
  }
  auto at = [](std::vector<std::uint64_t>& v, std::size_t i) { return v.begin() + static_cast<std::ptrdiff_t>(i); };
  while (runs.size() > 2) {  // more than one run: merge each pair of neighbours (the last, odd one is copied)
    merged.resize(keys.size());
    next.assign(1, 0);
    for (std::size_t r = 0; r + 1 < runs.size(); r += 2) {
      const std::size_t a = runs[r], m = runs[r + 1], e = r + 2 < runs.size() ? runs[r + 2] : m;
      std::merge(at(keys, a), at(keys, m), at(keys, m), at(keys, e), at(merged, a));
      next.push_back(e);
    }
    keys.swap(merged), runs.swap(next);
  }
  wall_grain_.resize(keys.size()), wall_index_.resize(keys.size());
  wall_delta2_.assign(keys.size(), 0.0);
  walls_per_grain_ = 0;
  for (std::size_t c = 0, run = 0; c < keys.size(); ++c) {
    wall_grain_[c] = static_cast<std::uint32_t>(keys[c] >> 32), wall_index_[c] = static_cast<std::uint32_t>(keys[c]);
    run = c > 0 && wall_grain_[c] == wall_grain_[c - 1] ? run + 1 : 1;
    walls_per_grain_ = std::max(walls_per_grain_, static_cast<std::uint32_t>(run));
  }
  if constexpr (KeepsPairs<P>) wall_rebuild_ = cells_.version();
}

}  // namespace silo
