#pragma once
// The soft-sphere DEM step, templated on where the candidate pairs come from: the cell list
// (native_backend/) or Box2D's broadphase (box2d_backend/). Everything else, the integrator, the
// contact law, the walls, the checks, is this one code. Included by the two .cpp files that
// instantiate it.
#include "engine/block_cut.h"
#include "engine/soft_sphere_backend.h"

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <stdexcept>

#include <omp.h>
#include <immintrin.h>
#include <cstring>

#include "src/core/lane_extremes.h"
#include "src/core/parallel_for.h"

namespace silo {

template <class P>
SoftSphereBackend<P>::SoftSphereBackend(GrainState initial, const BackendConfig& config, const std::vector<WallSegment>& walls,
                             SceneEvents* events)
    : s_(std::move(initial)), cfg_(config), grain_params_(config.contact), wall_params_(config.walls), walls_(walls),
      events_(events) {
  const Effects& e = cfg_.effects;
  material_law_ = !grain_params_.paper_law() || !wall_params_.paper_law();
  if (!cfg_.species.empty()) {
    const SpeciesLaws& sl = cfg_.species;
    material_law_ = true, species_count_ = sl.first_id.size();
    for (const ContactParams& p : sl.pair) species_laws_.emplace_back(p, cfg_.dt);
    for (const ContactParams& p : sl.wall) species_wall_laws_.emplace_back(p, cfg_.dt);
    // Species differ in parameters, not in sub-models: the force loop is compiled for one composition.
    const auto same_models = [](const std::vector<ContactParams>& laws) {
      return std::all_of(laws.begin(), laws.end(), [&](const ContactParams& p) {
        return p.normal == laws.front().normal && p.tangential == laws.front().tangential && p.rolling == laws.front().rolling;
      });
    };
    if (sl.pair.empty() || sl.wall.empty() || !same_models(sl.pair) || !same_models(sl.wall))
      throw std::invalid_argument("species: every pair's law (and every wall's) must have the same sub-models");
    std::uint32_t ids_end = 0;
    for (const std::uint32_t id : s_.id) ids_end = std::max(ids_end, id + 1);
    species_of_id_.assign(ids_end, 0);
    for (std::size_t a = 1; a < species_count_; ++a)
      std::fill(species_of_id_.begin() + std::min<std::size_t>(sl.first_id[a], ids_end), species_of_id_.end(), static_cast<std::uint8_t>(a));
  }
  if (material_law_) grain_law_ = MaterialLaw(grain_params_, cfg_.dt), wall_law_ = MaterialLaw(wall_params_, cfg_.dt);
  if (e.friction && !e.normal_damping && !material_law_)
    throw std::invalid_argument("effects: friction without normal damping (gamma_t = ratio x gamma_n)");
  refresh_derived();
  compute_forces();
}

// The force loop compiled for each active set of effects: bit k of the index is damping,
// friction, rotation, polydispersity, recording, then (32 + effects) the fused step (friction
// implies damping in this law; the fused step never records).
template <class P>
template <std::size_t... I>
constexpr std::array<typename SoftSphereBackend<P>::ForceLoop, sizeof...(I)> SoftSphereBackend<P>::force_loops(std::index_sequence<I...>) {
  return {&SoftSphereBackend::template compute_forces_impl<(I & 1) != 0, (I & 2) != 0 && (I & 1) != 0, (I & 4) != 0, (I & 8) != 0,
                                                           (I & 16) != 0 && I < 32, I >= 32>...};
}

template <class P>
void SoftSphereBackend<P>::compute_forces(bool kick, bool step) {
  if (material_law_) return compute_material_forces(step);
  static constexpr auto loops = force_loops(std::make_index_sequence<48>{});
  const Effects& e = cfg_.effects;
  const std::size_t index = (e.normal_damping ? 1 : 0) | (e.friction ? 2 : 0) | (e.rotation ? 4 : 0) |
                            (e.polydispersity ? 8 : 0) | (kick ? 32 : record_ ? 16 : 0);
  (this->*loops[index])();
}

template <class P>
void SoftSphereBackend<P>::refresh_derived() {
  const std::size_t n = s_.size();
  const bool rotation = cfg_.effects.rotation;
  wall_rebuild_ = -1, runs_rebuild_ = -1, known_moved_ = -1;  // the walls or the grains changed
  fx_.assign(n, 0);
  fy_.assign(n, 0);
  torque_.assign(rotation ? n : 0, 0);  // no rotation: no torque array at all
  inv_mass_.resize(n);
  inv_inertia_.resize(rotation ? n : 0);
  double r_max = 0;
  mass_min_ = radius_min_ = INFINITY, mass_max_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    inv_mass_[i] = 1 / s_.mass[i];
    if (rotation) inv_inertia_[i] = 2 / (s_.mass[i] * s_.radius[i] * s_.radius[i]);  // I = m r^2 / 2
    r_max = std::max(r_max, s_.radius[i]);
    radius_min_ = std::min(radius_min_, s_.radius[i]);
    mass_min_ = std::min(mass_min_, s_.mass[i]), mass_max_ = std::max(mass_max_, s_.mass[i]);
  }
  radius_max_ = r_max;
  step_end_.valid = false;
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

// Pair finders that hand out their pair list and each grain's pairs (the Verlet list) can run the
// force loop on several threads.
template <class P>
concept ListsPairs = requires(const P p) {
  p.pairs();
  p.first_pair();
  p.last_pair();
};

// Pair finders that keep pairs between steps are told when the grains changed under them.
template <class P>
concept KeepsPairs = requires(P p, CheckpointWriter& w, CheckpointReader& r) {
  p.invalidate();
  p.save(w);
  p.load(r);
};

template <class P>
SweepCounts SoftSphereBackend<P>::sweep_counts() const {
  // The threads' pair loop and two steps per sweep run only over a list of pairs.
  if constexpr (ListsPairs<P>) {
    static_assert(P::kEdgeBlock == kPairBlock, "the list puts its pairs across strips' edges last in these blocks");
    return {two_step_sweeps_, two_steps_declined_, thread_pair_seconds()};
  } else {
    return {};
  }
}

template <class P>
void SoftSphereBackend<P>::state_changed() {
  if constexpr (KeepsPairs<P>) cells_.invalidate();
  refresh_derived();
  compute_forces();
}

template <class P>
void SoftSphereBackend<P>::set_walls(const std::vector<WallSegment>& walls) {
  const std::vector<WallSegment> before = std::move(walls_);
  walls_ = walls;
  if (material_law_) rename_wall_history(before);
  refresh_derived();
  compute_forces();
}

template <class P>
void SoftSphereBackend<P>::advance(long steps) {
  const bool g = cfg_.effects.gravity, w = cfg_.effects.rotation;
  if (g) w ? this->template advance_impl<true, true>(steps) : this->template advance_impl<true, false>(steps);
  else w ? this->template advance_impl<false, true>(steps) : this->template advance_impl<false, false>(steps);
}

// Whether the sweep about to start is sure to end its first step needing neither a new list nor
// a grain moved by the scene (a reinsertion or removal; its counts and records may wait for the
// sweep's end), from what the last step left (step_end_): then its second step may follow
// in the same sweep. A bound on every grain's drift in that step: it starts at the last step's
// speeds (last_farthest_ / dt), and its two half kicks add at most dt (|F| / m + g), where
//  - each contact's |F_n| <= k_n delta + gamma_n |u_n| (Eq. 1; |u_n| <= 2 v, gamma_n largest for
//    the heaviest pair, Eq. 4) and |F_t| <= mu |F_n| (Eq. 3), delta at most the deepest overlap
//    since the last call plus the last drift of both grains;
//  - a grain touches at most `neighbours` others: their centres lie within 2 r_max of its own and
//    at least gap = 2 r_min - delta from each other, so discs of diameter gap around them are
//    disjoint inside a disc of radius 2 r_max + gap / 2; and at most walls_per_grain_ walls.
// Loose (about 3x the real largest force), but the drift it allows is still far below what the
// list and the scene need (about 1e-3 d against 0.1 d in the paper silo).
template <class P>
bool SoftSphereBackend<P>::first_step_needs_nothing(double pair_stiffness, double wall_stiffness, double pair_gamma_max,
                                                 double wall_gamma_max) {
  if (!step_end_.valid) return false;
  const double dt = cfg_.dt, speed = last_farthest_ / dt;
  const double overlap = std::max(0.0, deepest_.overlap) + 2 * last_farthest_;
  const double gap = 2 * radius_min_ - overlap;
  if (!(gap > 0) || !(mass_min_ > 0)) return false;
  const double neighbours = std::floor(std::pow((2 * radius_max_ + gap / 2) / (gap / 2), 2));
  const double pair_force = (1 + cfg_.contact.friction) * (pair_stiffness * overlap + pair_gamma_max * 2 * speed);
  const double wall_force = (1 + cfg_.walls.friction) * (wall_stiffness * overlap + wall_gamma_max * 2 * speed);
  const double accel = (neighbours * pair_force + walls_per_grain_ * wall_force) / mass_min_ + std::fabs(cfg_.gravity);
  const double drift = (1 + 1e-6) * dt * (speed + dt * accel);
  drift_bound_ = drift;
  if constexpr (KeepsPairs<P>) {
    double displaced = cells_.displacement_bound();
    if (step_end_.rebuild == cells_.rebuilds()) displaced = std::min(displaced, step_end_.displaced);
    if (!((displaced + drift) * (displaced + drift) < (1 - 1e-6) * P::kMoveLimit2)) return false;
  }
  return !(events_ && events_->may_move_grains_after(step_end_.extremes, drift));
}

template <class P>
void SoftSphereBackend<P>::set_threads(int threads) {
  threads_ = std::clamp(threads, 1, static_cast<int>(kMaxPieces));
  owner_rebuild_ = -1;  // a new cut of the pairs at the next evaluation
  batches_.resize(static_cast<std::size_t>(threads_));
  if constexpr (requires { cells_.set_threads(threads_); }) cells_.set_threads(threads_);
  if (events_) events_->set_threads(threads_);
  if (threads_ == 1) pair_fx_ = {}, pair_fy_ = {}, pair_torque_ = {}, blocks_ = {};
}

template <class P>
long SoftSphereBackend<P>::neighbour_rebuilds() const {
  if constexpr (KeepsPairs<P>) return cells_.rebuilds();
  else return -1;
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
                        &inv_inertia_, &scratch_, &pair_fx_, &pair_fy_, &pair_torque_, &listed_gamma_, &wall_blocks_,
                        &second_wall_delta2_})
    bytes += v->capacity() * sizeof(double);
  for (const auto* v : {&wall_grain_, &wall_index_, &serial_late_, &block_need_}) bytes += v->capacity() * sizeof(std::uint32_t);
  bytes += wall_delta2_.capacity() * sizeof(double) + serial_runs_.capacity() * sizeof(Run);
  bytes += (wall_keys_.capacity() + wall_keys_merged_.capacity()) * sizeof(std::uint64_t) +
           (wall_key_runs_.capacity() + wall_key_runs_next_.capacity()) * sizeof(std::size_t);
  for (const auto& runs : runs_) bytes += runs.capacity() * sizeof(Run);
  bytes += pair_history_.memory_bytes() + wall_history_.memory_bytes() + contact_out_.capacity() * sizeof(ContactOut) +
           material_pairs_.capacity() * sizeof(material_pairs_[0]) + history_keys_.capacity() * sizeof(std::uint64_t);
  return bytes + cells_.memory_bytes() + contacts_.capacity() * sizeof(ContactRecord) + blocks_.capacity() * sizeof(PairBlock) +
         owner_.capacity() + batches_.capacity() * sizeof(ContactBatch);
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
  if (material_law_) pair_history_.save(w), wall_history_.save(w);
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
  if (material_law_) pair_history_.load(r), wall_history_.load(r);
}

template <class P>
void SoftSphereBackend<P>::reorder_by_cell() {
  // Uses the cell list of the last force evaluation (with a Verlet list, of its last rebuild):
  // the order only matters for speed.
  if constexpr (KeepsPairs<P>)
    if (cells_.in_cell_order()) return;  // nothing moved in the order since
  const std::vector<std::uint32_t>& order = cells_.cell_order();
  const std::size_t n = s_.size();
  if (order.size() != n) return;
  scratch_.resize(n);
  auto permute = [&](std::vector<double>& v) {
    parallel_for(threads_, n, [&](std::size_t k0, std::size_t k1) {
      for (std::size_t k = k0; k < k1; ++k) scratch_[k] = v[order[k]];
    });
    v.swap(scratch_);
  };
  // Forces are not permuted: compute_forces() overwrites them next.
  permute(s_.x), permute(s_.y), permute(s_.vx), permute(s_.vy), permute(s_.omega);
  permute(s_.radius), permute(s_.mass), permute(inv_mass_);
  if (!inv_inertia_.empty()) permute(inv_inertia_);  // absent without rotation
  scratch_id_.resize(n);
  for (std::size_t k = 0; k < n; ++k) scratch_id_[k] = s_.id[order[k]];
  s_.id.swap(scratch_id_);
  if constexpr (KeepsPairs<P>) cells_.renumber_in_cell_order(scratch_);  // the same list, renamed
}

}  // namespace silo

#include "engine/integrator_impl.h"
#include "engine/force_stages_impl.h"
#include "engine/serial_schedule_impl.h"
#include "engine/threaded_schedule_impl.h"
#include "engine/wall_candidates_impl.h"
#include "engine/material_forces.h"  // the laws beyond the paper's: after the concepts above
