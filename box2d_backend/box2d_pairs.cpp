#include "box2d_backend/box2d_pairs.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace silo {
namespace {

float down(double v) { return std::nextafter(static_cast<float>(v), -std::numeric_limits<float>::infinity()); }
float up(double v) { return std::nextafter(static_cast<float>(v), std::numeric_limits<float>::infinity()); }

std::uint64_t key(std::uint32_t i, std::uint32_t j) {
  if (i > j) std::swap(i, j);
  return (static_cast<std::uint64_t>(i) << 32) | j;
}

void* as_user_data(std::size_t i) { return reinterpret_cast<void*>(static_cast<std::uintptr_t>(i + 1)); }
std::uint32_t index_of(void* p) { return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(p) - 1); }

}  // namespace

b2AABB Box2DPairs::box(double x, double y) const {
  b2AABB b;
  b.lowerBound.Set(down(x - half_), down(y - half_));  // outward: contains the true AABB
  b.upperBound.Set(up(x + half_), up(y + half_));
  return b;
}

void Box2DPairs::reset(const double* x, const double* y, std::size_t n) {
  for (std::int32_t p : proxy_) broadphase_.DestroyProxy(p);
  proxy_.resize(n);
  for (std::size_t i = 0; i < n; ++i) proxy_[i] = broadphase_.CreateProxy(box(x[i], y[i]), as_user_data(i));
  last_x_.assign(x, x + n);
  last_y_.assign(y, y + n);
  pairs_.clear();
  known_.clear();
}

void Box2DPairs::build(const double* x, const double* y, std::size_t n, double cell_size, double, double) {
  const bool resized = n != proxy_.size() || cell_size / 2 != half_;
  half_ = cell_size / 2;
  if (resized) {
    reset(x, y, n);  // new or removed grains: the indices changed
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const b2Vec2 moved(static_cast<float>(x[i] - last_x_[i]), static_cast<float>(y[i] - last_y_[i]));
      broadphase_.MoveProxy(proxy_[i], box(x[i], y[i]), moved);
      last_x_[i] = x[i], last_y_[i] = y[i];
    }
  }
  broadphase_.UpdatePairs(this);
  // Prune what can no longer touch: the fat AABBs are apart.
  const auto end = std::remove_if(pairs_.begin(), pairs_.end(), [&](const auto& p) {
    if (broadphase_.TestOverlap(proxy_[p.first], proxy_[p.second])) return false;
    known_.erase(key(p.first, p.second));
    return true;
  });
  pairs_.erase(end, pairs_.end());
}

void Box2DPairs::AddPair(void* a, void* b) {
  const std::uint32_t i = index_of(a), j = index_of(b);
  if (i == j || !known_.insert(key(i, j)).second) return;
  pairs_.emplace_back(std::min(i, j), std::max(i, j));
}

}  // namespace silo
