#include "src/core/scene_events.h"

#include <algorithm>
#include <cmath>

#include <omp.h>

#include "src/core/lane_extremes.h"
#include "src/core/parallel_for.h"

namespace silo {

// Where the grain was before this step's drift: x_old = x - dt v_half, exact to round-off.
bool SceneEvents::needs_handling(const GrainState& s, std::size_t i) const {
  const double left = -geom_.width / 2, right = geom_.width / 2;
  const double y = s.y[i], x = s.x[i];
  const double y_old = y - dt_ * s.vy[i], x_old = x - dt_ * s.vx[i];
  return (y_old >= 0) != (y >= 0) || (y > 0 && ((x_old >= left) != (x >= left) || (x_old <= right) != (x <= right))) ||
         y < -reinsert_below_;
}

// A superset test, from three extremes of the block (two lanes at a time):
//  - reinsertion: the lowest y is below the reinsertion level;
//  - the base: a grain crosses y = 0 only where |y| <= |dt v_y| (y_old = y - dt v_y changes
//    sign), so the smallest |y| - |dt v_y| is <= 0;
//  - a side wall: a grain crosses x = +-W/2 only where |x| + |dt v_x| >= W/2.
// The margins (1e-9 relative) cover the round-off of y_old and x_old, even contracted to an FMA.
SceneEvents::Extremes SceneEvents::extremes(const GrainState& s, std::size_t i0, std::size_t i1) const {
  const double dt = dt_;
  const double* __restrict xs = s.x.data();
  const double* __restrict ys = s.y.data();
  const double* __restrict vxs = s.vx.data();
  const double* __restrict vys = s.vy.data();
  const double k = 1 + 1e-9;
  // Four grains an iteration, in two independent pairs of lanes (src/core/lane_extremes.h).
  Lanes lowest[2] = {Lanes::all(INFINITY), Lanes::all(INFINITY)}, nearest[2] = {lowest[0], lowest[0]};
  Lanes outer[2] = {Lanes::all(-INFINITY), Lanes::all(-INFINITY)};
  const Lanes k2 = Lanes::all(k), dt2 = Lanes::all(dt);
  std::size_t i = i0;
  for (; i + 4 <= i1; i += 4)
    for (std::size_t l = 0; l < 2; ++l) {
      const Lanes y = Lanes::load(ys + i + 2 * l);
      lowest[l] = min(lowest[l], y);
      nearest[l] = min(nearest[l], abs(y) - k2 * abs(dt2 * Lanes::load(vys + i + 2 * l)));
      outer[l] = max(outer[l], abs(Lanes::load(xs + i + 2 * l)) + k2 * abs(dt2 * Lanes::load(vxs + i + 2 * l)));
    }
  double low = min(lowest[0], lowest[1]).lowest(), nearest_base = min(nearest[0], nearest[1]).lowest();
  double outermost = max(outer[0], outer[1]).highest();
  for (; i < i1; ++i) {
    low = std::min(low, ys[i]);
    nearest_base = std::min(nearest_base, std::fabs(ys[i]) - k * std::fabs(dt * vys[i]));
    outermost = std::max(outermost, std::fabs(xs[i]) + k * std::fabs(dt * vxs[i]));
  }
  return {low, nearest_base, outermost};
}

bool SceneEvents::may_need_handling(const Extremes& e) const {
  // (A NaN grain never needs handling, every comparison with it being false; the stability
  // monitor stops such a run.)
  return !(e.lowest_y >= -reinsert_below_) || !(e.nearest_base > 0) || !(e.outermost < (1 - 1e-9) * geom_.width / 2);
}

void SceneEvents::handle(GrainState& s, std::size_t i) {
  const double left = -geom_.width / 2, right = geom_.width / 2;
  const double y = s.y[i], x = s.x[i];
  const double y_old = y - dt_ * s.vy[i], x_old = x - dt_ * s.vx[i];
  if ((y_old >= 0) != (y >= 0)) {
    const double x_cross = x_old + (x - x_old) * (y_old / (y_old - y));
    if (geom_.over_outlet(x_cross)) discharged += (y < 0) ? 1 : -1;
    else record_loss(s, i, "the base");
  }
  if (y > 0 && (x_old >= left) != (x >= left)) record_loss(s, i, "the left wall");
  if (y > 0 && (x_old <= right) != (x <= right)) record_loss(s, i, "the right wall");
  if (y < -reinsert_below_) {
    if (reinsert_) reinsert(s, i);
    else leaving_.push_back(i);
  }
}

void SceneEvents::after_drift(GrainState& s) {
  const std::size_t n = s.size();
  // Handling a grain changes only that grain, and whether a grain needs it depends only on its
  // own state: the threaded scan flags the same grains, handled in the same order.
  // By blocks of kScanBlock grains: a block in which no grain can need handling (nearly all) is
  // passed over. Each thread lists the grains of its piece that need it, in order; they are
  // handled in grain order, on one thread.
  found_.resize(static_cast<std::size_t>(std::max(threads_, 1)));
  for (auto& f : found_) f.clear();
  parallel_for(threads_, n, [&](std::size_t i0, std::size_t i1) {
    std::vector<std::size_t>& found = found_[static_cast<std::size_t>(omp_get_thread_num())];
    for (std::size_t b = i0; b < i1; b += kScanBlock) {
      const std::size_t e = std::min(i1, b + kScanBlock);
      if (any_needs_handling(s, b, e))
        for (std::size_t i = b; i < e; ++i)
          if (needs_handling(s, i)) found.push_back(i);
    }
  });
  for (const auto& found : found_)
    for (const std::size_t i : found) handle(s, i);
  remove_leaving_and_limit_speed(s, n);
}

void SceneEvents::handle_found(GrainState& s, const std::vector<std::size_t>& found) {
  for (const std::size_t i : found) handle(s, i);
  remove_leaving_and_limit_speed(s, s.size());
}

void SceneEvents::remove_leaving_and_limit_speed(GrainState& s, std::size_t n) {
  if (!leaving_.empty()) {  // keep the order of the others; the backend sees the new size
    std::size_t out = 0, next = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (next < leaving_.size() && leaving_[next] == i) {
        ++next;
        continue;
      }
      s.x[out] = s.x[i], s.y[out] = s.y[i], s.vx[out] = s.vx[i], s.vy[out] = s.vy[i], s.omega[out] = s.omega[i];
      s.radius[out] = s.radius[i], s.mass[out] = s.mass[i], s.id[out] = s.id[i];
      ++out;
    }
    for (auto* v : {&s.x, &s.y, &s.vx, &s.vy, &s.omega, &s.radius, &s.mass}) v->resize(out);
    s.id.resize(out);
    removed += static_cast<long>(leaving_.size());
    leaving_.clear();
  }
  if (speed_limit_ > 0) {
    const double v2max = speed_limit_ * speed_limit_;
    for (std::size_t i = 0; i < s.size(); ++i) {  // s.size(), not n: grains may have been removed
      const double v2 = s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i];
      if (v2 > v2max) {
        const double f = speed_limit_ / std::sqrt(v2);
        s.vx[i] *= f, s.vy[i] *= f;
      }
      // Spin is limited the same way, at the rim: |omega| r <= v_max.
      s.omega[i] = std::clamp(s.omega[i], -speed_limit_ / s.radius[i], speed_limit_ / s.radius[i]);
    }
  }
}

void SceneEvents::record_loss(const GrainState& s, std::size_t i, const char* through) {
  if (lost++ == 0) first_loss = {s.id[i], s.x[i], s.y[i], through};
}

void SceneEvents::reinsert(GrainState& s, std::size_t i) {
  // A random x, then just above the highest grain in the column the grain will occupy (every
  // grain whose disc reaches within r of that x): it cannot overlap anything, and it lands on
  // the local surface of the pile instead of stacking on the grains still in flight elsewhere;
  // never below a hopper wall.
  const double r = s.radius[i];
  const double x = rng_.uniform(-geom_.width / 2 + r, geom_.width / 2 - r);
  double top = geom_.floor_under(x, r);
  for (std::size_t j = 0; j < s.size(); ++j)
    if (j != i && std::fabs(s.x[j] - x) < r + s.radius[j]) top = std::max(top, s.y[j] + s.radius[j]);
  const double y_new = top + r + 1e-3 * r;
  energy_added += s.mass[i] * gravity_ * (y_new - s.y[i]);
  s.x[i] = x;
  s.y[i] = y_new;
  ++reinserted;
}

void SceneEvents::save(CheckpointWriter& w) const {
  w.i64(reinserted), w.i64(removed), w.i64(lost), w.i64(discharged);
  w.f64(energy_added);
  w.f64(speed_limit_);
  w.text(rng_.state());
}

void SceneEvents::load(CheckpointReader& r) {
  reinserted = r.i64(), removed = r.i64(), lost = r.i64(), discharged = r.i64();
  energy_added = r.f64();
  speed_limit_ = r.f64();
  rng_.set_state(r.text());
}

}  // namespace silo
