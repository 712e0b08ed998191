#pragma once
// The soft-sphere DEM step, templated on where the candidate pairs come from: the cell list
// (native_backend/) or Box2D's broadphase (box2d_backend/). Everything else, the integrator, the
// contact law, the walls, the checks, is this one code. Included by the two .cpp files that
// instantiate it.
#include "native_backend/soft_sphere_backend.h"

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <stdexcept>

namespace silo {

template <class P>
SoftSphereBackend<P>::SoftSphereBackend(GrainState initial, const BackendConfig& config, const std::vector<WallSegment>& walls,
                             SceneEvents* events)
    : s_(std::move(initial)), cfg_(config), grain_params_(config.contact), wall_params_(config.walls), walls_(walls),
      events_(events) {
  const Effects& e = cfg_.effects;
  if (e.friction && !e.normal_damping)
    throw std::invalid_argument("effects: friction without normal damping (gamma_t = ratio x gamma_n)");
  refresh_derived();
  compute_forces();
}

// The force loop compiled for each active set of effects: bit k of the index is damping,
// friction, rotation, polydispersity, recording (friction implies damping in this law).
template <class P>
template <std::size_t... I>
constexpr std::array<typename SoftSphereBackend<P>::ForceLoop, sizeof...(I)> SoftSphereBackend<P>::force_loops(std::index_sequence<I...>) {
  return {&SoftSphereBackend::template compute_forces_impl<(I & 1) != 0, (I & 2) != 0 && (I & 1) != 0, (I & 4) != 0, (I & 8) != 0,
                                              (I & 16) != 0>...};
}

template <class P>
void SoftSphereBackend<P>::compute_forces() {
  static constexpr auto loops = force_loops(std::make_index_sequence<32>{});
  const Effects& e = cfg_.effects;
  const std::size_t index = (e.normal_damping ? 1 : 0) | (e.friction ? 2 : 0) | (e.rotation ? 4 : 0) |
                            (e.polydispersity ? 8 : 0) | (record_ ? 16 : 0);
  (this->*loops[index])();
}

template <class P>
void SoftSphereBackend<P>::refresh_derived() {
  const std::size_t n = s_.size();
  const bool rotation = cfg_.effects.rotation;
  fx_.assign(n, 0);
  fy_.assign(n, 0);
  torque_.assign(rotation ? n : 0, 0);  // no rotation: no torque array at all
  inv_mass_.resize(n);
  inv_inertia_.resize(rotation ? n : 0);
  double r_max = 0;
  for (std::size_t i = 0; i < n; ++i) {
    inv_mass_[i] = 1 / s_.mass[i];
    if (rotation) inv_inertia_[i] = 2 / (s_.mass[i] * s_.radius[i] * s_.radius[i]);  // I = m r^2 / 2
    r_max = std::max(r_max, s_.radius[i]);
  }
  if (!cfg_.effects.polydispersity && n > 0) {
    // Equal grains: one pair effective mass, one reach, one damping coefficient for every pair.
    for (std::size_t i = 1; i < n; ++i)
      if (s_.mass[i] != s_.mass[0] || s_.radius[i] != s_.radius[0])
        throw std::invalid_argument("effects.polydispersity is off, but the grains differ in size");
    const double m = s_.mass[0];
    uniform_.reach = s_.radius[0] + s_.radius[0];
    uniform_.pair_mass = m * m / (m + m);
    uniform_.wall_mass = m;
  }
  cell_size_ = std::max(2 * r_max, 1e-12);
  // The grid's x range: the walls' extent, or the grains' if there are no walls.
  x_min_ = 1e300, x_max_ = -1e300;
  for (const auto& w : walls_) {
    x_min_ = std::min({x_min_, w.a.x, w.b.x});
    x_max_ = std::max({x_max_, w.a.x, w.b.x});
  }
  for (std::size_t i = 0; i < n; ++i) {
    x_min_ = std::min(x_min_, s_.x[i] - cell_size_);
    x_max_ = std::max(x_max_, s_.x[i] + cell_size_);
  }
  if (x_min_ > x_max_) x_min_ = 0, x_max_ = 1;
}

// Pair finders that keep pairs between steps are told when the grains changed under them.
template <class P>
concept KeepsPairs = requires(P p, CheckpointWriter& w, CheckpointReader& r) {
  p.invalidate();
  p.save(w);
  p.load(r);
};

template <class P>
void SoftSphereBackend<P>::state_changed() {
  if constexpr (KeepsPairs<P>) cells_.invalidate();
  refresh_derived();
  compute_forces();
}

template <class P>
void SoftSphereBackend<P>::set_walls(const std::vector<WallSegment>& walls) {
  walls_ = walls;
  refresh_derived();
  compute_forces();
}

template <class P>
void SoftSphereBackend<P>::advance(long steps) {
  const bool g = cfg_.effects.gravity, w = cfg_.effects.rotation;
  if (g) w ? this->template advance_impl<true, true>(steps) : this->template advance_impl<true, false>(steps);
  else w ? this->template advance_impl<false, true>(steps) : this->template advance_impl<false, false>(steps);
}

template <class P>
template <bool kGravity, bool kRotation>
void SoftSphereBackend<P>::advance_impl(long steps) {
  const double dt = cfg_.dt, h = dt / 2, g = cfg_.gravity;
  auto half_kick = [&] {
    const std::size_t n = s_.size();
    double* vx = s_.vx.data();
    double* vy = s_.vy.data();
    for (std::size_t i = 0; i < n; ++i) {
      vx[i] += h * fx_[i] * inv_mass_[i];
      if constexpr (kGravity) vy[i] += h * (fy_[i] * inv_mass_[i] - g);
      else vy[i] += h * (fy_[i] * inv_mass_[i]);  // the same rounding as with g = 0 above
    }
    if constexpr (kRotation) {
      double* w = s_.omega.data();
      for (std::size_t i = 0; i < n; ++i) w[i] += h * torque_[i] * inv_inertia_[i];
    }
  };
  if (timing_) lap_ = std::chrono::steady_clock::now();
  for (long step = 0; step < steps; ++step) {
    half_kick();
    const std::size_t n = s_.size();
    double* x = s_.x.data();
    double* y = s_.y.data();
    const double* vx = s_.vx.data();
    const double* vy = s_.vy.data();
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += dt * vx[i];
      y[i] += dt * vy[i];
    }
    lap(times_.integration);
    if (events_) {
      events_->after_drift(s_);
      if (s_.size() != n) refresh_derived();  // grains were removed (no reinsertion)
    }
    lap(times_.scene_events);
    if ((steps_ + 1) % 100 == 0) reorder_by_cell();  // swaps the arrays
    lap(times_.integration);
    compute_forces();
    half_kick();
    lap(times_.integration);
    ++steps_;
  }
}

template <class P>
template <bool kDamping, bool kFriction, bool kRotation, bool kPoly, bool kRecord>
void SoftSphereBackend<P>::compute_forces_impl() {
  const std::size_t n = s_.size();
  std::fill(fx_.begin(), fx_.end(), 0.0);
  std::fill(fy_.begin(), fy_.end(), 0.0);
  if constexpr (kRotation) std::fill(torque_.begin(), torque_.end(), 0.0);
  const double* x = s_.x.data();
  const double* y = s_.y.data();
  const double* vx = s_.vx.data();
  const double* vy = s_.vy.data();
  const double* w = s_.omega.data();
  const double* r = s_.radius.data();
  const double* m = s_.mass.data();
  double* fx = fx_.data();
  double* fy = fy_.data();
  double* tq = torque_.data();

  // Grain-grain contacts. n points from i to j; the law returns the force on i.
  cells_.build(x, y, n, cell_size_, x_min_, x_max_);
  lap(times_.neighbour_search);
  long pair_contacts = 0, wall_contacts = 0;
  const LinearSpringDashpotT<kDamping, kFriction> law(grain_params_), wall_law(wall_params_);
  const Uniform uni = uniform_;
  const double pair_gamma = law.damping(uni.pair_mass), wall_gamma = wall_law.damping(uni.wall_mass);
  double pair_overlap2 = 0, wall_overlap2 = 0;  // sums of delta^2, for the elastic energy
  if constexpr (kRecord) contacts_.clear();
  cells_.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) {
    const double dx = x[j] - x[i], dy = y[j] - y[i];
    const double reach = kPoly ? r[i] + r[j] : uni.reach;
    const double d2 = dx * dx + dy * dy;
    if (d2 >= reach * reach || d2 == 0) return;
    const double dist = std::sqrt(d2);
    const Vec2 nrm{dx / dist, dy / dist};
    Vec2 u{0, 0};  // relative velocity at the contact, only where a dashpot needs it
    if constexpr (kDamping) {
      u = Vec2{vx[i] - vx[j], vy[i] - vy[j]};
      if constexpr (kRotation) u = u + perp(r[i] * w[i] + r[j] * w[j], nrm);
    }
    const double overlap = reach - dist;
    ++pair_contacts;
    if (overlap > deepest_.overlap) deepest_ = {overlap, s_.id[i], static_cast<long>(s_.id[j])};
    pair_overlap2 += overlap * overlap;
    const double gamma = kPoly ? law.damping(m[i] * m[j] / (m[i] + m[j])) : pair_gamma;
    const ContactForce f = law.evaluate_with_damping(overlap, nrm, u, gamma);
    const Vec2 total = f.normal + f.tangential;
    if constexpr (kRecord)
      contacts_.push_back({s_.id[i], static_cast<long>(s_.id[j]), -1, overlap, -dot(f.normal, nrm),
                           dot(f.tangential, perp(1, nrm)), nrm.x, nrm.y});
    fx[i] += total.x, fy[i] += total.y;
    fx[j] -= total.x, fy[j] -= total.y;
    if constexpr (kRotation && kFriction) {
      // Torque about each centre from the tangential force at the contact point (arm R n).
      const double t = cross(nrm, f.tangential);
      tq[i] += r[i] * t;
      tq[j] += r[j] * t;
    }
  });

  lap(times_.pair_forces);

  // Grain-wall contacts: the closest point of each segment (an end point is a corner).
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    const WallSegment& wall = walls_[k];
    const Vec2 ab = wall.b - wall.a;
    const double len2 = dot(ab, ab);
    const double inv_len2 = len2 > 0 ? 1 / len2 : 0;
    // Only grains within r_max of the segment's box can touch it: those in the cells around it.
    // Each grain gets at most one force per wall, added in wall order, whatever order the grains
    // are visited in: the same sums as a loop over every grain.
    const double reach = cell_size_ / 2;
    cells_.for_each_grain_near(std::min(wall.a.x, wall.b.x) - reach, std::max(wall.a.x, wall.b.x) + reach,
                               std::min(wall.a.y, wall.b.y) - reach, std::max(wall.a.y, wall.b.y) + reach,
                               [&](std::uint32_t i) {
      const Vec2 p{x[i], y[i]};
      const double t = std::clamp(dot(p - wall.a, ab) * inv_len2, 0.0, 1.0);
      const Vec2 d = (wall.a + t * ab) - p;
      const double d2 = dot(d, d);
      if (d2 >= r[i] * r[i] || d2 == 0) return;
      const double dist = std::sqrt(d2);
      const Vec2 nrm = (1 / dist) * d;
      Vec2 u{0, 0};
      if constexpr (kDamping) {
        u = Vec2{vx[i], vy[i]};
        if constexpr (kRotation) u = u + perp(r[i] * w[i], nrm);
      }
      const double overlap = r[i] - dist;
      ++wall_contacts;
      if (overlap > deepest_.overlap) deepest_ = {overlap, s_.id[i], -1};
      wall_overlap2 += overlap * overlap;
      const ContactForce f = wall_law.evaluate_with_damping(overlap, nrm, u, kPoly ? wall_law.damping(m[i]) : wall_gamma);
      if constexpr (kRecord)
        contacts_.push_back({s_.id[i], -1, static_cast<long>(k), overlap, -dot(f.normal, nrm),
                             dot(f.tangential, perp(1, nrm)), nrm.x, nrm.y});
      fx[i] += f.normal.x + f.tangential.x;
      fy[i] += f.normal.y + f.tangential.y;
      if constexpr (kRotation && kFriction) tq[i] += r[i] * cross(nrm, f.tangential);
    });
  }
  elastic_energy_ = 0.5 * (law.stiffness() * pair_overlap2 + wall_law.stiffness() * wall_overlap2);
  pair_contacts_ = pair_contacts, wall_contacts_ = wall_contacts;
  lap(times_.wall_forces);
}

template <class P>
void SoftSphereBackend<P>::lap(double& phase) {
  if (!timing_) return;
  const auto now = std::chrono::steady_clock::now();
  phase += std::chrono::duration<double>(now - lap_).count();
  lap_ = now;
}

template <class P>
std::size_t SoftSphereBackend<P>::memory_bytes() const {
  std::size_t bytes = s_.id.capacity() * sizeof(std::uint32_t) + scratch_id_.capacity() * sizeof(std::uint32_t);
  for (const auto* v : {&s_.x, &s_.y, &s_.vx, &s_.vy, &s_.omega, &s_.radius, &s_.mass, &fx_, &fy_, &torque_, &inv_mass_,
                        &inv_inertia_, &scratch_})
    bytes += v->capacity() * sizeof(double);
  return bytes + cells_.memory_bytes() + contacts_.capacity() * sizeof(ContactRecord);
}

template <class P>
OverlapRecord SoftSphereBackend<P>::take_largest_overlap() {
  const OverlapRecord r = deepest_;
  deepest_ = {};
  return r;
}

template <class P>
void SoftSphereBackend<P>::save(CheckpointWriter& w) const {
  w.i64(steps_);
  for (const auto* v : {&s_.x, &s_.y, &s_.vx, &s_.vy, &s_.omega, &s_.radius, &s_.mass, &fx_, &fy_, &torque_}) w.doubles(*v);
  w.u32s(s_.id);
  // The grid's x range was fixed when the walls were last set; a different range would order
  // the pairs differently and change the sums in the last bits.
  w.f64(cell_size_), w.f64(x_min_), w.f64(x_max_);
  w.f64(elastic_energy_);
  if constexpr (KeepsPairs<P>) cells_.save(w);
}

template <class P>
void SoftSphereBackend<P>::load(CheckpointReader& r) {
  steps_ = r.i64();
  for (auto* v : {&s_.x, &s_.y, &s_.vx, &s_.vy, &s_.omega, &s_.radius, &s_.mass}) *v = r.doubles();
  std::vector<double> fx = r.doubles(), fy = r.doubles(), tq = r.doubles();
  s_.id = r.u32s();
  refresh_derived();
  cell_size_ = r.f64(), x_min_ = r.f64(), x_max_ = r.f64();
  elastic_energy_ = r.f64();
  deepest_ = {};  // what set_walls() saw on the state before loading is not this run's
  for (const auto* v : {&s_.y, &s_.vx, &s_.vy, &s_.omega, &s_.radius, &s_.mass, &fx, &fy})
    if (v->size() != s_.size()) throw std::runtime_error("checkpoint: grain arrays of different lengths");
  if (tq.size() != torque_.size()) throw std::runtime_error("checkpoint: written with another rotation effect");
  if (s_.id.size() != s_.size()) throw std::runtime_error("checkpoint: grain ids do not match the grain count");
  fx_ = std::move(fx), fy_ = std::move(fy), torque_ = std::move(tq);
  // The pair finder of the last force evaluation: reorder_by_cell() uses its cell order at the
  // next multiple of 100, and a Verlet list is rebuilt from its saved reference positions.
  if constexpr (KeepsPairs<P>) cells_.load(r);
  else cells_.build(s_.x.data(), s_.y.data(), s_.size(), cell_size_, x_min_, x_max_);
}

template <class P>
void SoftSphereBackend<P>::reorder_by_cell() {
  // Uses the cell list of the last force evaluation: positions moved by one step only, and the
  // order only matters for speed.
  const std::vector<std::uint32_t>& order = cells_.cell_order();
  const std::size_t n = s_.size();
  if (order.size() != n) return;
  scratch_.resize(n);
  auto permute = [&](std::vector<double>& v) {
    for (std::size_t k = 0; k < n; ++k) scratch_[k] = v[order[k]];
    v.swap(scratch_);
  };
  // Forces are not permuted: compute_forces() overwrites them next.
  permute(s_.x), permute(s_.y), permute(s_.vx), permute(s_.vy), permute(s_.omega);
  permute(s_.radius), permute(s_.mass), permute(inv_mass_);
  if (!inv_inertia_.empty()) permute(inv_inertia_);  // absent without rotation
  scratch_id_.resize(n);
  for (std::size_t k = 0; k < n; ++k) scratch_id_[k] = s_.id[order[k]];
  s_.id.swap(scratch_id_);
  if constexpr (KeepsPairs<P>) cells_.invalidate();  // the indices it holds are stale
}

}  // namespace silo
