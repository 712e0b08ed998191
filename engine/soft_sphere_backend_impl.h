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

// kKicks half kicks in a row (the second half kick of one step, then the first of the next, with
// the same forces), then the drift if kDrift: one pass over the grains [i0, i1), each grain's
// arithmetic exactly that of separate passes. The arrays do not overlap (__restrict): without it
// the compiler must assume a store to a velocity may change a force, and does not vectorise.
// kZero: the forces are then set to zero, for the next evaluation to add to.
template <int kKicks, bool kDrift, bool kGravity, bool kRotation, bool kZero>
[[gnu::always_inline]] inline void kick_drift_body(std::size_t i0, std::size_t i1, double* __restrict x, double* __restrict y,
                                                   double* __restrict vx, double* __restrict vy, double* __restrict w,
                                                   double* __restrict fx, double* __restrict fy, double* __restrict tq,
                                                   const double* __restrict im, const double* __restrict ii, double h,
                                                   double g, double dt) {
  for (std::size_t i = i0; i < i1; ++i) {
    for (int k = 0; k < kKicks; ++k) {
      vx[i] += h * fx[i] * im[i];
      if constexpr (kGravity) vy[i] += h * (fy[i] * im[i] - g);
      else vy[i] += h * (fy[i] * im[i]);  // the same rounding as with g = 0 above
      if constexpr (kRotation) w[i] += h * tq[i] * ii[i];
    }
    if constexpr (kDrift) x[i] += dt * vx[i], y[i] += dt * vy[i];
    if constexpr (kZero) {
      fx[i] = 0, fy[i] = 0;
      if constexpr (kRotation) tq[i] = 0;
    }
  }
}

// Compiled for SSE2 and for AVX2, the same bits (engine/step_vectors.h).
template <int kKicks, bool kDrift, bool kGravity, bool kRotation, bool kZero>
[[gnu::target("avx2")]] void kick_drift_avx2(std::size_t i0, std::size_t i1, double* x, double* y, double* vx, double* vy,
                                             double* w, double* fx, double* fy, double* tq, const double* im,
                                             const double* ii, double h, double g, double dt) {
  kick_drift_body<kKicks, kDrift, kGravity, kRotation, kZero>(i0, i1, x, y, vx, vy, w, fx, fy, tq, im, ii, h, g, dt);
}
template <int kKicks, bool kDrift, bool kGravity, bool kRotation, bool kZero = false>
void kick_drift_range(std::size_t i0, std::size_t i1, double* x, double* y, double* vx, double* vy, double* w, double* fx,
                      double* fy, double* tq, const double* im, const double* ii, double h, double g, double dt) {
  if (step_vectors() == StepVectors::avx2)
    kick_drift_avx2<kKicks, kDrift, kGravity, kRotation, kZero>(i0, i1, x, y, vx, vy, w, fx, fy, tq, im, ii, h, g, dt);
  else
    kick_drift_body<kKicks, kDrift, kGravity, kRotation, kZero>(i0, i1, x, y, vx, vy, w, fx, fy, tq, im, ii, h, g, dt);
}

template <class P>
template <bool kGravity, bool kRotation>
void SoftSphereBackend<P>::advance_impl(long steps) {
  const double dt = cfg_.dt, h = dt / 2, g = cfg_.gravity;
  auto kick_drift = [&]<int kKicks, bool kDrift>() {
    if constexpr (kDrift && KeepsPairs<P>) cells_.forget_bound();  // the list's next build checks exactly
    parallel_for(threads_, s_.size(), [&](std::size_t i0, std::size_t i1) {
      kick_drift_range<kKicks, kDrift, kGravity, kRotation>(i0, i1, s_.x.data(), s_.y.data(), s_.vx.data(), s_.vy.data(),
                                                            s_.omega.data(), fx_.data(), fy_.data(), torque_.data(),
                                                            inv_mass_.data(), inv_inertia_.data(), h, g, dt);
    });
  };
  auto after_drift = [&] {
    const std::size_t n = s_.size();
    events_->after_drift(s_);
    if (s_.size() != n) refresh_derived();  // grains were removed (no reinsertion)
  };
  // The fused step: one pass over the grains per step instead of five (forces, walls, kicks and
  // drift, the scene's scan, the displacement check), each grain finishing its step while it is
  // in cache (complete, in compute_forces_impl): the same arithmetic in the same order, so the
  // same bits. Not with a pair finder that keeps no list (Box2D), while recording contacts, or
  // with a speed limit (it changes the velocities between the scene's scan and its handling);
  // nor in the last step, which ends on its second half kick, without a drift.
  const bool fused = ListsPairs<P> && !record_ && !(events_ && events_->limits_speed()) && !material_law_;
  // One slot per thread for the scene's grains, the check and the farthest drift, and one more
  // for the second wave of a sweep that takes two steps.
  const std::size_t slots = static_cast<std::size_t>(threads_) + 1;
  found_.resize(slots), moved_.resize(slots), farthest_.resize(slots);
  forces_zeroed_ = false;
  // The end of one fused step, from the slots [k0, k1): the list's bound, the scene's grains,
  // and whether the list must be rebuilt before the next.
  auto end_of_fused_step = [&](std::size_t k0, std::size_t k1) {
    bool moved = false;
    last_farthest_ = 0;
    step_end_ = StepEnd{};
    step_end_.valid = true;
    if constexpr (KeepsPairs<P>) step_end_.rebuild = cells_.rebuilds();
    for (std::size_t k = k0; k < k1; ++k) {
      moved = moved || moved_[k] != 0, last_farthest_ = std::max(last_farthest_, farthest_[k].distance);
      step_end_.displaced = std::max(step_end_.displaced, farthest_[k].displaced), step_end_.extremes.fold(farthest_[k].extremes);
    }
    if constexpr (KeepsPairs<P>) cells_.drifted(last_farthest_);
    if (events_) {
      // The scene's grains in grain order: each thread found those of its runs in order.
      found_all_.clear();
      for (std::size_t k = k0; k < k1; ++k) found_all_.insert(found_all_.end(), found_[k].begin(), found_[k].end());
      std::sort(found_all_.begin(), found_all_.end());
      const std::size_t n = s_.size();
      for (const std::size_t i : found_all_)
        if (events_->moves(s_.y[i])) step_end_.valid = false;  // the extremes are not of where the grains go
      if (k0 == 0 && second_done_ && !first_found_.empty()) {
        // The first step of a sweep that took two: its grains took the second since. The scene
        // sees each as the first step left it (first_found_, all it reads of a grain it moves
        // none of; first_step_needs_nothing ruled moving one out), and counts and records.
        auto swap = [&] {
          for (FoundState& f : first_found_)
            std::swap(s_.x[f.i], f.x), std::swap(s_.y[f.i], f.y), std::swap(s_.vx[f.i], f.vx), std::swap(s_.vy[f.i], f.vy);
        };
        swap();
        events_->handle_found(s_, found_all_);
        swap();
      } else {
        events_->handle_found(s_, found_all_);
      }
      if (s_.size() != n) refresh_derived();  // grains were removed (no reinsertion); the list is rebuilt
      else if constexpr (KeepsPairs<P>)
        for (const std::size_t i : found_all_) {  // a reinserted grain moved after the check
          const double d2 = cells_.largest_displacement2(s_.x.data(), s_.y.data(), i, i + 1);
          moved = moved || d2 > P::kMoveLimit2;
          cells_.displaced(d2);
        }
      lap(times_.scene_events);
    }
    known_moved_ = moved ? 1 : 0;
  };
  const bool may_take_two = ListsPairs<P> && !worth_threads(threads_, s_.size()) &&
                            (two_steps_mode_ == TwoSteps::always ||
                             (two_steps_mode_ == TwoSteps::automatic && s_.size() >= kTwoStepsFrom));
  if (timing_) lap_ = std::chrono::steady_clock::now();
  step_end_.valid = false;  // the grains may have been changed since the last call
  for (long step = 0; step < steps; ++step) {
    if (step == 0) {  // later steps had theirs at the end of the one before
      kick_drift.template operator()<1, true>();
      lap(times_.integration);
      if (events_) after_drift();
      lap(times_.scene_events);
    }
    if ((steps_ + 1) % 100 == 0) reorder_by_cell();  // swaps the arrays
    lap(times_.integration);
    if (fused && step + 1 < steps) {
      // Two steps in this sweep where both are fused and the second does not reorder the grains.
      two_steps_ = may_take_two && step + 2 < steps && (steps_ + 2) % 100 != 0;
      second_done_ = false, unchecked_ = 0;
      first_found_.clear();
      for (auto& f : found_) f.clear();
      std::fill(moved_.begin(), moved_.end(), 0);
      std::fill(farthest_.begin(), farthest_.end(), Farthest{});
      compute_forces(true);
      two_steps_ = false;
      forces_zeroed_ = true;
      double bound = 0;  // the list's bound at the sweep's start
      if constexpr (KeepsPairs<P>) bound = cells_.displacement_bound();
      end_of_fused_step(0, static_cast<std::size_t>(threads_));
      if (second_done_) {
        ++steps_, ++step;
        const double first_farthest = last_farthest_;
        two_step_drift_ratio_ = std::max(two_step_drift_ratio_, first_farthest / drift_bound_);
        end_of_fused_step(static_cast<std::size_t>(threads_), slots);
        // A run the second wave did not check, which one step after the other would have checked
        // (complete): the next build checks every grain.
        if constexpr (KeepsPairs<P>) {
          if (known_moved_ == 0 && bound + first_farthest + unchecked_ >= P::kCheckFrom) known_moved_ = -1;
          step_end_.displaced = std::max(step_end_.displaced, bound + first_farthest + unchecked_);  // those runs
        }
      }
    } else {
      step_end_.valid = false;
      compute_forces(false, true);
      forces_zeroed_ = false;
      if (step + 1 < steps) {
        kick_drift.template operator()<2, true>();  // this step's last half kick, the next one's first
        lap(times_.integration);
        if (events_) after_drift();
        lap(times_.scene_events);
      } else {
        kick_drift.template operator()<1, false>();
        lap(times_.integration);
      }
    }
    ++steps_;
  }
}

// One force evaluation's state, shared by its stages: the per-contact kernels (contact_kernels.h)
// and the running sums.
template <class P>
template <bool kD, bool kF, bool kR, bool kPo, bool kRec, bool kK>
struct SoftSphereBackend<P>::ForceStep {
  static constexpr bool kDamping = kD, kFriction = kF, kRotation = kR, kPoly = kPo, kRecord = kRec, kKick = kK;
  std::size_t n;
  PairKernel<kD, kF, kR, kPo> pairs;
  ForceSums<kR, kF> sums;
  WallKernel<kD, kF, kR, kPo, kRec> walls;
  bool threaded = false;     // the pairs on several threads (threaded_schedule)
  bool check_likely = true;  // this step will likely run the list's displacement check (complete_grains)
  long pair_contacts = 0, wall_contacts = 0;
  double pair_overlap2 = 0;  // the pairs' sum of delta^2, taken in blocks of kPairBlock pairs
};

// The force evaluation, in stages: the neighbours (find_pairs), the pairs and walls on one thread
// (serial_schedule) or several (threaded_schedule), each grain completed as soon as its forces
// are (complete_grains), then the elastic energy.
// The elastic energy's sums of delta^2 are taken in blocks (of kPairBlock listed pairs; the
// walls' per candidate, or per block of kGrainBlock grains without a list), the blocks summed in
// order: the threaded schedule adds the same numbers in the same order. The deepest overlap is a
// maximum with ties broken by grain ids (deeper()), which does not depend on the order either.
template <class P>
template <bool kDamping, bool kFriction, bool kRotation, bool kPoly, bool kRecord, bool kKick>
void SoftSphereBackend<P>::compute_forces_impl() {
  const std::size_t n = s_.size();
  const double* x = s_.x.data();
  const double* y = s_.y.data();
  const double* vx = s_.vx.data();
  const double* vy = s_.vy.data();
  const double* w = s_.omega.data();
  const double* r = s_.radius.data();
  const double* m = s_.mass.data();
  const std::uint32_t* ids = s_.id.data();
  double* fx = fx_.data();
  double* fy = fy_.data();
  double* tq = torque_.data();

  // Grain-grain contacts. n points from i to j; the law returns the force on i.
  if constexpr (KeepsPairs<P>) cells_.build(x, y, n, cell_size_, x_min_, x_max_, known_moved_);
  else cells_.build(x, y, n, cell_size_, x_min_, x_max_);
  known_moved_ = -1;
  lap(times_.neighbour_search);
  const LinearSpringDashpotT<kDamping, kFriction> law(grain_params_), wall_law(wall_params_);
  const Uniform uni = uniform_;
  ForceStep<kDamping, kFriction, kRotation, kPoly, kRecord, kKick> st{
      n,
      {x, y, vx, vy, w, r, m, uni.reach, law, law.damping(uni.pair_mass), step_vectors()},
      {fx, fy, tq, r, ids},
      {walls_.data(), x, y, vx, vy, w, r, m, ids, fx, fy, tq, wall_law, wall_law.damping(uni.wall_mass), &contacts_}};
  if constexpr (kRecord) contacts_.clear();
  wall_cursor_.resize(static_cast<std::size_t>(threads_) + 1);  // a slot per thread, and the second wave's
  if constexpr (ListsPairs<P> && !kRecord) st.threaded = worth_threads(threads_, n);
  if constexpr (!ListsPairs<P>) wall_blocks_.assign((n + kGrainBlock - 1) / kGrainBlock, 0.0);
  if constexpr (ListsPairs<P>) {
    find_listed(st);
    // Whether this step will likely run the list's displacement check (its bound is within two of
    // the last step's drifts of kCheckFrom): then the reference positions are prefetched too.
    st.check_likely = cells_.displacement_bound() + 2 * last_farthest_ >= P::kCheckFrom;
  }

  if (!st.threaded) serial_schedule(st);
  if constexpr (ListsPairs<P> && !kRecord)
    if (st.threaded) threaded_schedule(st);

  double wall_overlap2 = 0;
  if constexpr (ListsPairs<P>)
    for (double d2 : wall_delta2_) wall_overlap2 += d2;
  else
    for (double b : wall_blocks_) wall_overlap2 += b;
  elastic_energy_ = 0.5 * (law.stiffness() * st.pair_overlap2 + wall_law.stiffness() * wall_overlap2);
  pair_contacts_ = st.pair_contacts, wall_contacts_ = st.wall_contacts;
  lap(times_.wall_forces);
}

// What a list keeps from one rebuild to the next, found again after one: the grains near each
// wall with their gamma_n (find_wall_candidates), and gamma_n of each listed pair of unequal
// grains (the masses do not change in between: a sqrt and a division less per contact). The
// same arithmetic as computing them per step, so the same bits; and the mass, which nothing else
// in a step reads, is not loaded.
template <class P>
template <class S>
void SoftSphereBackend<P>::find_listed(S& st) {
  const double* m = s_.mass.data();
  if (wall_rebuild_ != cells_.version()) {
    find_wall_candidates();
    wall_gamma_.assign(wall_grain_.size(), -1.0);
    if constexpr (S::kPoly)
      for (std::size_t c = 0; c < wall_grain_.size(); ++c) wall_gamma_[c] = st.walls.law.damping(m[wall_grain_[c]]);
  }
  std::vector<double>& listed_gamma = listed_gamma_;
  const auto& pairs = cells_.pairs();
  if (!S::kPoly) {
    listed_gamma.resize(pairs.size());  // not read: equal grains share pair_gamma
  } else if (gamma_rebuild_ != cells_.rebuilds() || listed_gamma.size() != pairs.size()) {  // renamed grains keep their pairs' gamma_n
    listed_gamma.resize(pairs.size());
    const auto pk = st.pairs;
    parallel_for(threads_, pairs.size(), [&, pk](std::size_t p0, std::size_t p1) {
      for (std::size_t p = p0; p < p1; ++p) listed_gamma[p] = pk.gamma(pairs[p].first, pairs[p].second);
    });
    gamma_rebuild_ = cells_.rebuilds();
  }
}

// With a list: the grains near each wall are the same from one rebuild to the next (the cells
// hold the grains where they were at the rebuild), listed once in grain order, then wall order
// (find_wall_candidates). The grains [i0, i1) meet their walls in that order: each grain's
// forces are added in wall order, and each candidate keeps its delta^2. `hint`: where the last
// call ended (the runs come in grain order).
template <class P>
template <class S>
void SoftSphereBackend<P>::listed_walls_of(const S& st, std::size_t i0, std::size_t i1, long& contacts, OverlapRecord& deepest,
                                           double* delta2, std::size_t& hint) {
  const std::uint32_t* grain = wall_grain_.data();
  const std::size_t nc = wall_grain_.size();
  std::size_t c = hint;
  if (c > nc || (c < nc && grain[c] < i0) || (c > 0 && grain[c - 1] >= i0))
    c = static_cast<std::size_t>(std::lower_bound(grain, grain + nc, static_cast<std::uint32_t>(i0)) - grain);
  const double* gamma = wall_gamma_.data();
  const auto wk = st.walls;
  for (; c < nc && grain[c] < i1; ++c) delta2[c] = wk.contact(grain[c], wall_index_[c], S::kPoly ? gamma[c] : -1, contacts, deepest);
  hint = c;
}

// The grains [i0, i1), whose forces are complete: their walls, then (kKick, advance()'s fused
// step) the rest of their step while they are in cache: the second half kick, the next step's
// first half kick and drift (kick_drift_range, the same arithmetic), forces set to zero for the
// next evaluation, the scene's test of who crossed what, and the Verlet list's displacement
// check. `me`: the calling thread. `wave` 1: the second step of a sweep that takes two
// (serial_waves): its own slot for the scene's grains and the check, and its own walls' delta^2.
template <class P>
template <class S>
void SoftSphereBackend<P>::complete_grains(S& st, std::size_t i0, std::size_t i1, std::size_t me, long& contacts,
                                           OverlapRecord& deepest, int wave) {
  constexpr bool kRotation = S::kRotation;
  if (i0 >= i1) return;
  listed_walls_of(st, i0, i1, contacts, deepest, wave == 0 ? wall_delta2_.data() : second_wall_delta2_.data(),
                  wall_cursor_[wave == 0 ? me : static_cast<std::size_t>(threads_)].c);
  if constexpr (S::kKick) {
    const std::size_t n = st.n;
    // The arrays the pair loop does not touch come in bursts, a run at a time: above the
    // caches, ask for the next run's lines now (in the caches it only costs).
    if (n >= kPrefetchFrom)
      for (std::size_t g = i1, e = std::min(n, i1 + kRunLength); g < e; g += 64 / sizeof(double)) {
        __builtin_prefetch(inv_mass_.data() + g);
        if constexpr (kRotation) __builtin_prefetch(inv_inertia_.data() + g);
        if constexpr (ListsPairs<P>)
          if (st.check_likely) __builtin_prefetch(cells_.reference_x() + g), __builtin_prefetch(cells_.reference_y() + g);
      }
    const bool clock = me == 0 && !st.threaded && wave == 0;  // the second wave is clocked with the pairs
    const std::size_t slot = wave == 0 ? me : static_cast<std::size_t>(threads_);
    if (clock) lap(times_.wall_forces);
    double* sx = s_.x.data();
    double* sy = s_.y.data();
    double* fx = fx_.data();
    double* fy = fy_.data();
    double* tq = torque_.data();
    const double dt = cfg_.dt, h = dt / 2, g = cfg_.gravity;  // as advance_impl has them
    if (cfg_.effects.gravity)
      kick_drift_range<2, true, true, kRotation, true>(i0, i1, sx, sy, s_.vx.data(), s_.vy.data(), s_.omega.data(), fx, fy,
                                                       tq, inv_mass_.data(), inv_inertia_.data(), h, g, dt);
    else
      kick_drift_range<2, true, false, kRotation, true>(i0, i1, sx, sy, s_.vx.data(), s_.vy.data(), s_.omega.data(), fx, fy,
                                                        tq, inv_mass_.data(), inv_inertia_.data(), h, g, dt);
    if (clock) lap(times_.integration);
    if (events_) {
      const SceneEvents::Extremes e = events_->extremes(s_, i0, i1);
      farthest_[slot].extremes.fold(e);
      if (events_->may_need_handling(e))
        for (std::size_t i = i0; i < i1; ++i)
          if (events_->needs_handling(s_, i)) {
            found_[slot].push_back(i);
            if (wave == 0 && keep_first_found_) first_found_.push_back({i, s_.x[i], s_.y[i], s_.vx[i], s_.vy[i]});
          }
    }
    if (clock) lap(times_.scene_events);
    // The Verlet list's check, where its bound cannot rule out a grain skin / 2 away: every
    // grain of the run drifted at most dt times the run's largest speed. The second wave does not
    // know the first's farthest drift yet: it takes the last step's, and a run it did not check
    // for that is checked again at the sweep's end (unchecked_, advance_impl).
    if constexpr (ListsPairs<P>) {
      const double farthest = dt * std::sqrt(largest_square_sum(s_.vx.data(), s_.vy.data(), i0, i1));
      const double bound = cells_.displacement_bound() + (wave == 0 ? 0 : last_farthest_);
      // How far the run's grains may be from where the list was built (a bound, or exact where
      // checked), for the next sweep's choice of two steps.
      double displaced = bound + farthest;
      if (bound + farthest < P::kCheckFrom) {
        if (wave != 0) unchecked_ = std::max(unchecked_, farthest), displaced = 0;  // bounded at the sweep's end
      } else {
        const double d2 = cells_.largest_displacement2(s_.x.data(), s_.y.data(), i0, i1);
        if (d2 > P::kMoveLimit2) moved_[slot] = 1;
        displaced = std::sqrt(d2);
      }
      farthest_[slot].distance = std::max(farthest_[slot].distance, farthest);
      farthest_[slot].displaced = std::max(farthest_[slot].displaced, displaced);
    }
    if (clock) lap(times_.neighbour_search);
  }
}

// One thread: the listed pairs by batches (serial_waves), or pair by pair (recording the
// contacts, or a pair finder without a list), then the walls.
template <class P>
template <class S>
void SoftSphereBackend<P>::serial_schedule(S& st) {
  constexpr bool kRotation = S::kRotation, kFriction = S::kFriction;
  const std::size_t n = st.n;
  double* fx = fx_.data();
  double* fy = fy_.data();
  double* tq = torque_.data();
  const double* r = s_.radius.data();
  if (!S::kKick || !forces_zeroed_) {  // a fused step leaves them zero (complete_grains)
    std::fill(fx_.begin(), fx_.end(), 0.0);
    std::fill(fy_.begin(), fy_.end(), 0.0);
    if constexpr (kRotation) std::fill(torque_.begin(), torque_.end(), 0.0);
  }
  OverlapRecord deepest = deepest_;
  if constexpr (ListsPairs<P> && !S::kRecord) {
    serial_waves(st, deepest);
  } else {
    double block = 0;
    std::size_t in_block = 0;
    long pair_contacts = 0;
    // A local copy of the kernel: read through a reference, its constants are reloaded after
    // every store to a force (they are doubles too).
    const auto pk = st.pairs;
    auto one_pair = [&](std::uint32_t i, std::uint32_t j, double gamma_ij) {
      Hit h;
      if (pk.touch(i, j, gamma_ij, h)) {
        ++pair_contacts;
        // A contact can only be the deepest when at least as deep: this saves loading two ids.
        if (h.overlap >= deepest.overlap) deepest = deeper(deepest, {h.overlap, s_.id[i], static_cast<long>(s_.id[j])});
        block += h.overlap * h.overlap;
        if constexpr (S::kRecord)
          contacts_.push_back({s_.id[i], static_cast<long>(s_.id[j]), -1, h.overlap, -dot(h.f.normal, h.nrm),
                               dot(h.f.tangential, perp(1, h.nrm)), h.nrm.x, h.nrm.y});
        fx[i] += h.total.x, fy[i] += h.total.y;
        fx[j] -= h.total.x, fy[j] -= h.total.y;
        if constexpr (kRotation && kFriction) tq[i] += r[i] * h.torque, tq[j] += r[j] * h.torque;
      }
      if (++in_block == kPairBlock) st.pair_overlap2 += block, block = 0, in_block = 0;
    };
    if constexpr (ListsPairs<P>) {
      const auto* pair = cells_.pairs().data();
      const double* gamma = listed_gamma_.data();
      for (std::size_t p = 0, np = cells_.pairs().size(); p < np; ++p) one_pair(pair[p].first, pair[p].second, gamma[p]);
      st.pair_overlap2 += block;
      st.pair_contacts += pair_contacts;
      lap(times_.pair_forces);
      complete_grains(st, 0, n, 0, st.wall_contacts, deepest);
    } else {
      cells_.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) { one_pair(i, j, -1); });
      st.pair_overlap2 += block;
      st.pair_contacts += pair_contacts;
      lap(times_.pair_forces);
      // Grain-wall contacts without a list (Box2D): the grains near each wall. Each grain gets at
      // most one force per wall, added in wall order; delta^2 goes to its block of kGrainBlock grains.
      const auto wk = st.walls;
      for (std::size_t k = 0; k < walls_.size(); ++k)
        for_each_grain_near_wall(k, [&](std::uint32_t i) {
          if (i < n) wall_blocks_[i / kGrainBlock] += wk.contact(i, k, -1, st.wall_contacts, deepest);
        });
    }
  }
  deepest_ = deepest;
}

// Whether this sweep takes two steps (serial_waves), and what the second wave waits for: pair
// block b may go once the first wave has completed every grain the block names (block_need_; and
// block_late_ for a late grain, one reinserted since the last reordering, which completes once
// its last pair is done). Only where the first step is sure to end needing neither a new list nor
// a grain moved by the scene (first_step_needs_nothing): a step between the two would change the
// second's list or grains.
template <class P>
template <class S>
bool SoftSphereBackend<P>::plan_second_wave(const S& st) {
  const auto* pair = cells_.pairs().data();
  const std::size_t np = cells_.pairs().size();
  const std::size_t nb = (np + kPairBlock - 1) / kPairBlock;
  if (need_rebuild_ != cells_.version() || block_need_.size() != nb) {
    block_need_.assign(nb, 0);
    for (std::size_t p = 0; p < np; ++p) {
      std::uint32_t& need = block_need_[p / kPairBlock];
      need = std::max(need, std::max(pair[p].first, pair[p].second) + 1);
    }
    // The late grains' blocks, those from the grain's first pair to its last, wait for the
    // grain's own completion in the first wave (when its last pair is done), not for the
    // completed grains to reach its place in the grain order.
    block_late_.assign(nb, 0);
    const std::uint32_t* first = cells_.first_pair().data();
    for (const auto& [wait, g] : serial_late_order_)
      for (std::size_t b = first[g] / kPairBlock; b <= (wait - 1) / kPairBlock; ++b) block_late_[b] = std::max(block_late_[b], wait);
    auto is_late = [&](std::uint32_t i) { return std::binary_search(serial_late_.begin(), serial_late_.end(), i); };
    for (std::size_t b = 0; b < nb; ++b) {
      if (block_late_[b] == 0) continue;
      std::uint32_t need = 0;
      for (std::size_t p = b * kPairBlock, e = std::min(np, p + kPairBlock); p < e; ++p) {
        if (!is_late(pair[p].first)) need = std::max(need, pair[p].first + 1);
        if (!is_late(pair[p].second)) need = std::max(need, pair[p].second + 1);
      }
      block_need_[b] = need;
    }
    need_rebuild_ = cells_.version();
    // A pair across a strip's edge (a pair finder's strips) names a grain a strip ahead: the
    // second wave would wait a strip behind the first, out of the caches, and the sweep takes one step.
    second_wave_pays_ = true;
    for (std::size_t b = 0; b < nb; ++b)
      if (block_late_[b] == 0 && block_need_[b] > pair[b * kPairBlock].first + kSecondWaveReach) second_wave_pays_ = false;
  }
  if (!second_wave_pays_) return false;
  const auto& law = st.pairs.law;
  const auto& wall_law = st.walls.law;
  if (!first_step_needs_nothing(law.stiffness(), wall_law.stiffness(), law.damping(mass_max_ / 2), wall_law.damping(mass_max_))) {
    ++two_steps_declined_;
    return false;
  }
  second_wall_delta2_.resize(wall_delta2_.size());
  return true;
}

// One thread, the listed pairs by batches; the forces are added in list order, as one pair at a
// time would add them. Fused (kKick): after each block of pairs, the grains whose pairs are all
// done complete their step (find_runs): about one row of cells behind the pairs, so still in
// cache. Two steps in this sweep (two_steps_, set by advance_impl; plan_second_wave): a second
// wave of pairs, for the next step, runs behind the first, and a grain completes its second step
// once its second-wave pairs are done, a block or two of pairs behind the first wave's: each
// grain is read from memory once per two steps. The arithmetic is each step's, in the same
// order, so the bits are those of two sweeps.
template <class P>
template <class S>
void SoftSphereBackend<P>::serial_waves(S& st, OverlapRecord& deepest_so_far) {
  static_assert(kPairBlock % ContactBatch::kSize == 0, "the energy's blocks end at batch ends");
  // A local: through the reference, every store to a force could change it, and it is read per contact.
  OverlapRecord deepest = deepest_so_far;
  const std::size_t n = st.n;
  const auto* pair = cells_.pairs().data();
  const double* gamma = S::kPoly ? listed_gamma_.data() : nullptr;
  ContactBatch& batch = batches_.at(0);
  const auto evaluate = st.pairs;  // local copies: their constants stay in registers
  const auto add_serial = st.sums;
  if (S::kKick && runs_rebuild_ != cells_.version()) {
    const std::uint32_t* first = cells_.first_pair().data();
    const std::uint32_t* last = cells_.last_pair().data();
    find_runs(serial_runs_, serial_late_, n, 0, [](std::size_t) { return true; },
              [first, last](std::size_t i) { return first[i] > last[i] ? 0u : last[i] + 1; });
    serial_late_order_.clear();
    for (const std::uint32_t g : serial_late_) serial_late_order_.push_back({last[g] + 1, g});
    std::sort(serial_late_order_.begin(), serial_late_order_.end());
    runs_rebuild_ = cells_.version();
  }
  const std::size_t np = cells_.pairs().size();
  const std::size_t nb = (np + kPairBlock - 1) / kPairBlock;
  const auto& runs = serial_runs_;
  const auto& late = serial_late_order_;
  const std::size_t normal_runs = runs.size() - late.size();  // the late grains' runs come last
  const bool two = S::kKick && two_steps_ && plan_second_wave(st);
  long pair_contacts = 0, wall_contacts = 0;
  double overlap2 = 0, block = 0;
  std::size_t next_run = 0, next_late = 0;
  std::size_t done = 0;       // the first wave completed the grains [0, done), but for the late ones
  std::size_t late_done = 0;  // ... and the late ones waiting for fewer pairs than this
  bool first_done = false;    // ... and all of them
  struct Second {
    std::size_t block = 0, run = 0;  // the next pair block and run of grains
    double overlap2 = 0;
    long contacts = 0, wall_contacts = 0;
    OverlapRecord deepest{-INFINITY, 0, -1};  // never deeper than a contact
  } second;
  keep_first_found_ = two;
  auto second_wave = [&] {  // as far as the first wave's completed grains allow
    while (true) {
      const std::size_t pairs_done = std::min(np, second.block * kPairBlock);
      for (; second.run < runs.size() && runs[second.run].after <= pairs_done && runs[second.run].end <= done; ++second.run)
        complete_grains(st, runs[second.run].begin, runs[second.run].end, 0, second.wall_contacts, second.deepest, 1);
      if (second.block == nb || ((block_need_[second.block] > done || block_late_[second.block] > late_done) && !first_done)) break;
      const std::size_t q0 = second.block * kPairBlock, q1 = std::min(np, q0 + kPairBlock);
      double block2 = 0;  // the energy's block, as the first wave's
      for (std::size_t q = q0; q < q1; q += ContactBatch::kSize) {
        evaluate.evaluate_batch(pair, gamma, q, std::min(q1, q + ContactBatch::kSize), batch);
        add_serial.add_batch(pair, batch, second.deepest, block2);
        second.contacts += static_cast<long>(batch.count);
      }
      second.overlap2 += block2;
      ++second.block;
    }
  };
  // The first wave's grains whose pairs below p are all done (every grain's, at p = np: a grain
  // waits for 1 + its last pair at most).
  auto first_wave_through = [&](std::size_t p) {
    for (; next_run < normal_runs && runs[next_run].after <= p; ++next_run)
      complete_grains(st, runs[next_run].begin, runs[next_run].end, 0, wall_contacts, deepest);
    for (; next_late < late.size() && late[next_late].first <= p; ++next_late)
      complete_grains(st, late[next_late].second, late[next_late].second + 1, 0, wall_contacts, deepest);
  };
  for (std::size_t p0 = 0; p0 < np; p0 += ContactBatch::kSize) {
    const std::size_t p1 = std::min(np, p0 + ContactBatch::kSize);
    evaluate.evaluate_batch(pair, gamma, p0, p1, batch);
    add_serial.add_batch(pair, batch, deepest, block);
    pair_contacts += static_cast<long>(batch.count);
    if (p1 % kPairBlock == 0) {
      overlap2 += block, block = 0;  // the energy's blocks
      if constexpr (S::kKick) {
        lap(times_.pair_forces);
        first_wave_through(p1);
        if (two) {
          done = next_run == 0 ? 0 : runs[next_run - 1].end, late_done = p1;
          second_wave();
        }
      }
    }
  }
  overlap2 += block;
  lap(times_.pair_forces);
  if constexpr (S::kKick) {
    first_wave_through(np);
    if (two) {
      done = n, first_done = true;
      // first_step_needs_nothing ruled these out; had it been wrong, the second wave's grains
      // would have taken a step they must not take.
      bool moves = moved_[0] != 0;
      for (const FoundState& f : first_found_) moves = moves || events_->moves(f.y);
      if (moves) throw std::logic_error("two steps a sweep: the first step needed a new list or moved grains, which was ruled out");
      second_wave();
      for (; second.run < runs.size(); ++second.run)  // the late grains
        complete_grains(st, runs[second.run].begin, runs[second.run].end, 0, second.wall_contacts, second.deepest, 1);
      // The sweep's results are its second step's, as after two sweeps.
      overlap2 = second.overlap2, pair_contacts = second.contacts, wall_contacts = second.wall_contacts;
      deepest = deeper(deepest, second.deepest);
      wall_delta2_.swap(second_wall_delta2_);
      second_done_ = true, keep_first_found_ = false;
      ++two_step_sweeps_, two_step_late_grains_ += static_cast<long>(late.size());
      lap(times_.pair_forces);
    }
  } else {
    complete_grains(st, 0, n, 0, wall_contacts, deepest);
  }
  st.pair_overlap2 += overlap2, st.pair_contacts += pair_contacts, st.wall_contacts += wall_contacts;
  deepest_so_far = deepest;
}

// Several threads, one team for the whole evaluation. Each thread owns a contiguous range of
// pairs (by blocks) and one of grains (by grain blocks). A grain whose pairs all lie in one pair
// range (most: the list runs in cell order) gets its force summed there, as the serial schedule
// sums it. A grain whose pairs straddle ranges gets each pair's force from a slot of its own,
// summed afterwards over its pairs in list order: again the serial additions. Then each thread
// adds the walls' forces to its own grains. The bits do not depend on the number of threads.
template <class P>
template <class S>
void SoftSphereBackend<P>::threaded_schedule(S& st) {
  const std::size_t n = st.n;
  const std::size_t np = cells_.pairs().size(), nb = (np + kPairBlock - 1) / kPairBlock, ngb = (n + kGrainBlock - 1) / kGrainBlock;
  pair_fx_.resize(np), pair_fy_.resize(np);
  if constexpr (S::kRotation && S::kFriction) pair_torque_.resize(np);
  // The cut of the pair blocks among the threads (engine/block_cut.h), fixed from one rebuild or
  // renaming of the list to the next: equal time by a cost model, each block weighed by the last
  // evaluation's contacts in it (a touching pair costs about kContactCost untouching ones; the
  // bottom of a silo is denser than its top), corrected by each thread's pace since the last cut.
  const bool stale = owner_rebuild_ != cells_.version() || owner_.size() != n;
  if (stale) {
    const auto T = static_cast<std::size_t>(threads_);
    std::vector<double> weight(nb, static_cast<double>(kPairBlock));
    if (blocks_.size() == nb)
      for (std::size_t b = 0; b < nb; ++b) weight[b] += kContactCost * static_cast<double>(blocks_[b].contacts);
    std::vector<double> pace;
    if (thread_busy_.size() == T && thread_weight_.size() == T)
      for (std::size_t k = 0; k < T; ++k) pace.push_back(thread_weight_[k] > 0 ? thread_busy_[k].busy / thread_weight_[k] : 0.0);
    block_cut_ = cut_blocks(weight, T, block_cut_, pace);
    if (thread_busy_.size() != T) thread_busy_.assign(T, ThreadClock{});
    for (ThreadClock& c : thread_busy_) c.busy = 0;
    thread_weight_.assign(T, 0.0);
    for (std::size_t k = 0; k < T; ++k)
      for (std::size_t b = block_cut_[k]; b < block_cut_[k + 1]; ++b) thread_weight_[k] += weight[b];
  }
  blocks_.assign(nb, PairBlock{});
  thread_walls_.assign(static_cast<std::size_t>(threads_), PairBlock{});
  // Which thread owns each grain's force (kStraddles: none) depends on the list and the team:
  // found again after a rebuild of the list, by each thread for its own grains.
  if (stale) {
    owner_.resize(n);
    // The straddlers' index (find_shared) tags a pair's index with kSecond; checked once per list.
    if (np >= kSecond) throw std::length_error("Verlet list: too many pairs for 31-bit indices");
  }
  const auto T = static_cast<std::size_t>(threads_);
  straddlers_.resize(T), straddler_start_.resize(T), straddler_pairs_.resize(T), straddler_cursor_.resize(T);
  shared_pairs_.resize(T), runs_.resize(T), late_.resize(T);
  std::size_t team_used = 0;
  const bool zero_forces = !S::kKick || !forces_zeroed_;  // a fused step leaves them zero (complete_grains)
#pragma omp parallel num_threads(threads_)
  {
    ThreadShare t;
    t.me = static_cast<std::size_t>(omp_get_thread_num()), t.team = static_cast<std::size_t>(omp_get_num_threads());
    t.g0 = std::min(n, piece_begin(ngb, t.me, t.team) * kGrainBlock);
    t.g1 = std::min(n, piece_begin(ngb, t.me + 1, t.team) * kGrainBlock);
    if (zero_forces) {
      std::fill(fx_.data() + t.g0, fx_.data() + t.g1, 0.0), std::fill(fy_.data() + t.g0, fy_.data() + t.g1, 0.0);
      if constexpr (S::kRotation) std::fill(torque_.data() + t.g0, torque_.data() + t.g1, 0.0);
    }
    // The team may be smaller than asked (OMP_THREAD_LIMIT): then equal numbers of blocks.
    t.balanced = t.team + 1 == block_cut_.size();
    t.b0 = t.balanced ? block_cut_[t.me] : piece_begin(nb, t.me, t.team);
    t.b1 = t.balanced ? block_cut_[t.me + 1] : piece_begin(nb, t.me + 1, t.team);
    const bool recut = stale || t.team != owner_team_;
    if (recut) find_owners(st, t, nb);
    if (t.me == 0) team_used = t.team;
    // Every thread must see the owners and the zeroed forces before the pairs. With neither
    // new (the same cut, forces left zero by the last fused step), there is nothing to wait for.
    if (recut || zero_forces) {
#pragma omp barrier
    }
    if (recut) find_shared(st, t);
    long wall_contacts = 0;  // kept here and stored once at the end: the threads' entries share a cache line
    OverlapRecord wall_deepest;
    thread_pairs(st, t, wall_contacts, wall_deepest);
#pragma omp barrier
    sum_straddlers(st, t, wall_contacts, wall_deepest);
    thread_walls_[t.me] = {wall_contacts, 0, wall_deepest};
  }
  owner_rebuild_ = cells_.version(), owner_team_ = team_used;
  OverlapRecord deepest = deepest_;
  for (const PairBlock& acc : blocks_) {
    st.pair_contacts += acc.contacts;
    st.pair_overlap2 += acc.overlap2;
    deepest = deeper(deepest, acc.deepest);
  }
  for (const PairBlock& acc : thread_walls_) st.wall_contacts += acc.contacts, deepest = deeper(deepest, acc.deepest);
  deepest_ = deepest;
  lap(times_.pair_forces);  // walls included
}

// Thread t's grains' owners, by groups of kLine grains (a cache line of forces): a group that two
// threads would write in the pair phase is summed from the slots instead (a straddler), so no
// line is written by two cores at once. Grains without pairs are written by nobody.
template <class P>
template <class S>
void SoftSphereBackend<P>::find_owners(const S& /*st*/, const ThreadShare& t, std::size_t nb) {
  constexpr std::size_t kLine = 64 / sizeof(double);
  const std::size_t np = cells_.pairs().size();
  const std::uint32_t* first = cells_.first_pair().data();
  const std::uint32_t* last = cells_.last_pair().data();
  std::uint8_t* owner = owner_.data();
  std::size_t cut[kMaxPieces + 1];
  for (std::size_t k = 0; k <= t.team; ++k)
    cut[k] = std::min(np, (t.balanced ? block_cut_[k] : piece_begin(nb, k, t.team)) * kPairBlock);
  std::vector<std::uint32_t>& straddlers = straddlers_[t.me];
  straddlers.clear();
  for (std::size_t i0 = t.g0; i0 < t.g1; i0 += kLine) {
    const std::size_t i1 = std::min(t.g1, i0 + kLine);
    std::uint8_t group = kNoPairs;
    for (std::size_t i = i0; i < i1; ++i) {
      if (first[i] > last[i]) {
        owner[i] = kNoPairs;
        continue;
      }
      std::size_t k = 0;  // the pair range of the grain's first pair
      while (k + 1 < t.team && cut[k + 1] <= first[i]) ++k;
      owner[i] = last[i] < cut[k + 1] ? static_cast<std::uint8_t>(k) : kStraddles;
      group = group == kNoPairs || group == owner[i] ? owner[i] : kStraddles;
    }
    for (std::size_t i = i0; i < i1; ++i)
      if (owner[i] != kNoPairs && group == kStraddles) owner[i] = kStraddles, straddlers.push_back(static_cast<std::uint32_t>(i));
  }
}

// After every thread's owners: thread t's pairs with a grain it does not own (their forces go to
// slots), its runs of grains completed as soon as their pairs are done (the grains it owns, and
// those of its grain range without pairs), and each of its straddlers' pairs in list order (a
// counting sort of the pairs from the first straddler's first pair to the last one's last).
template <class P>
template <class S>
void SoftSphereBackend<P>::find_shared(const S& /*st*/, const ThreadShare& t) {
  const std::size_t n = s_.size(), np = cells_.pairs().size();
  const auto* pair = cells_.pairs().data();
  const std::uint32_t* first = cells_.first_pair().data();
  const std::uint32_t* last = cells_.last_pair().data();
  const std::uint8_t* owner = owner_.data();
  const auto mine = static_cast<std::uint8_t>(t.me);
  const std::vector<std::uint32_t>& straddlers = straddlers_[t.me];
  std::vector<std::uint32_t>& shared = shared_pairs_[t.me];
  shared.clear();
  for (std::size_t p = t.b0 * kPairBlock, e = std::min(np, t.b1 * kPairBlock); p < e; ++p)
    if (owner[pair[p].first] != mine || owner[pair[p].second] != mine) shared.push_back(static_cast<std::uint32_t>(p));
  find_runs(runs_[t.me], late_[t.me], n, static_cast<std::uint32_t>(std::min(np, t.b0 * kPairBlock)),
            [&](std::size_t i) { return owner[i] == mine || (owner[i] == kNoPairs && i >= t.g0 && i < t.g1); },
            [&](std::size_t i) { return owner[i] == mine ? last[i] + 1 : 0u; });
  std::vector<std::uint32_t>& sstart = straddler_start_[t.me];
  std::vector<std::uint32_t>& spairs = straddler_pairs_[t.me];
  std::vector<std::uint32_t>& cursor = straddler_cursor_[t.me];
  sstart.assign(straddlers.size() + 1, 0);
  std::uint32_t p_lo = 0xffffffffu, p_hi = 0;
  for (const std::uint32_t i : straddlers) p_lo = std::min(p_lo, first[i]), p_hi = std::max(p_hi, last[i]);
  // f(k, entry) for each end of those pairs that is straddler k: entry is the pair's index, with
  // kSecond where the straddler is the pair's second grain.
  auto each_straddler_end = [&](auto&& f) {
    auto visit = [&](std::uint32_t g, std::uint32_t entry) {
      if (owner[g] != kStraddles || g < t.g0 || g >= t.g1) return;
      f(static_cast<std::size_t>(std::lower_bound(straddlers.begin(), straddlers.end(), g) - straddlers.begin()), entry);
    };
    for (std::uint32_t p = p_lo; p <= p_hi && p < np; ++p) visit(pair[p].first, p), visit(pair[p].second, p | kSecond);
  };
  each_straddler_end([&](std::size_t k, std::uint32_t) { ++sstart[k + 1]; });
  for (std::size_t k = 0; k < straddlers.size(); ++k) sstart[k + 1] += sstart[k];
  spairs.resize(sstart.back());
  cursor.assign(sstart.begin(), sstart.end() - 1);
  each_straddler_end([&](std::size_t k, std::uint32_t entry) { spairs[cursor[k]++] = entry; });
}

// Thread t's pair blocks. A pair whose grains it owns both is added in place, as the serial
// schedule adds it; a pair with a grain of another thread leaves its force in its slot, or zero
// where it does not touch (adding a zero leaves a sum unchanged: a sum from +0 is never -0). Its
// runs of grains complete as their pairs are done (kKick).
template <class P>
template <class S>
void SoftSphereBackend<P>::thread_pairs(S& st, const ThreadShare& t, long& wall_contacts, OverlapRecord& wall_deepest) {
  constexpr bool kTorque = S::kRotation && S::kFriction;
  const double started = omp_get_wtime();  // this thread's pair blocks (thread_busy_)
  const std::size_t np = cells_.pairs().size();
  const auto* pair = cells_.pairs().data();
  const std::uint8_t* owner = owner_.data();
  const std::uint32_t* ids = s_.id.data();
  const double* r = s_.radius.data();
  double* fx = fx_.data();
  double* fy = fy_.data();
  double* tq = torque_.data();
  double* pfx = pair_fx_.data();
  double* pfy = pair_fy_.data();
  double* ptq = pair_torque_.data();
  const auto mine = static_cast<std::uint8_t>(t.me);
  const std::vector<std::uint32_t>& shared = shared_pairs_[t.me];
  const std::vector<Run>& runs = runs_[t.me];
  const double* gamma = S::kPoly ? listed_gamma_.data() : nullptr;
  ContactBatch& batch = batches_[t.me];
  const auto evaluate_here = st.pairs;  // this thread's copies: their constants in registers
  const auto add_here = st.sums;
  std::size_t next_run = 0, next_shared = 0;
  for (std::size_t b = t.b0; b < t.b1; ++b) {
    PairBlock acc;
    const std::size_t e = std::min(np, (b + 1) * kPairBlock);
    for (std::size_t q0 = b * kPairBlock; q0 < e; q0 += ContactBatch::kSize) {
      const std::size_t q1 = std::min(e, q0 + ContactBatch::kSize);
      const std::size_t first_shared = next_shared;
      for (; next_shared < shared.size() && shared[next_shared] < q1; ++next_shared) {
        const std::uint32_t p = shared[next_shared];
        pfx[p] = 0, pfy[p] = 0;
        if constexpr (kTorque) ptq[p] = 0;
      }
      evaluate_here.evaluate_batch(pair, gamma, q0, q1, batch);
      acc.contacts += static_cast<long>(batch.count);
      // Most batches hold no pair with a grain of another thread: then the serial additions,
      // without asking who owns each grain (a cost even for a team of one).
      if (next_shared == first_shared) {
        add_here.add_batch(pair, batch, acc.deepest, acc.overlap2);
        continue;
      }
      for (std::size_t k = 0; k < batch.count; ++k) {
        const std::uint32_t p = batch.pair[k];
        const auto [i, j] = pair[p];
        const bool own_i = owner[i] == mine, own_j = owner[j] == mine;
        const double overlap = batch.overlap[k], tx = batch.fx[k], ty = batch.fy[k];
        if (overlap >= acc.deepest.overlap) acc.deepest = deeper(acc.deepest, {overlap, ids[i], static_cast<long>(ids[j])});
        acc.overlap2 += overlap * overlap;
        if (own_i) {
          fx[i] += tx, fy[i] += ty;
          if constexpr (kTorque) tq[i] += r[i] * batch.torque[k];
        }
        if (own_j) {
          fx[j] -= tx, fy[j] -= ty;
          if constexpr (kTorque) tq[j] += r[j] * batch.torque[k];
        }
        if (!own_i || !own_j) {
          pfx[p] = tx, pfy[p] = ty;
          if constexpr (kTorque) ptq[p] = batch.torque[k];
        }
      }
    }
    blocks_[b] = acc;
    if constexpr (S::kKick)
      for (; next_run < runs.size() && runs[next_run].after <= e; ++next_run)
        complete_grains(st, runs[next_run].begin, runs[next_run].end, t.me, wall_contacts, wall_deepest);
  }
  for (; next_run < runs.size(); ++next_run)  // all pairs of the grains it owns lie in its range
    complete_grains(st, runs[next_run].begin, runs[next_run].end, t.me, wall_contacts, wall_deepest);
  if (t.balanced) {
    const double seconds = omp_get_wtime() - started;
    thread_busy_[t.me].busy += seconds, thread_busy_[t.me].total += seconds;
  }
}

// After every thread's pairs: thread t's straddling grains, each pair's force from its slot in
// list order, then completed by runs of consecutive indices (they come in groups of a cache line).
template <class P>
template <class S>
void SoftSphereBackend<P>::sum_straddlers(S& st, const ThreadShare& t, long& wall_contacts, OverlapRecord& wall_deepest) {
  const std::vector<std::uint32_t>& straddlers = straddlers_[t.me];
  const std::uint32_t* sstart = straddler_start_[t.me].data();
  const std::uint32_t* spairs = straddler_pairs_[t.me].data();
  const double* pfx = pair_fx_.data();
  const double* pfy = pair_fy_.data();
  const double* ptq = pair_torque_.data();
  const double* r = s_.radius.data();
  for (std::size_t s = 0; s < straddlers.size(); ++s) {
    const std::uint32_t i = straddlers[s];
    double sx = 0, sy = 0, sq = 0;
    for (std::uint32_t k = sstart[s], e = sstart[s + 1]; k < e; ++k) {
      const std::uint32_t p = spairs[k] & ~kSecond;
      if (spairs[k] & kSecond) sx -= pfx[p], sy -= pfy[p];
      else sx += pfx[p], sy += pfy[p];
      if constexpr (S::kRotation && S::kFriction) sq += r[i] * ptq[p];
    }
    fx_[i] = sx, fy_[i] = sy;
    if constexpr (S::kRotation) torque_[i] = sq;
  }
  for (std::size_t a = 0, b = 0; a < straddlers.size(); a = b) {
    for (b = a + 1; b < straddlers.size() && straddlers[b] == straddlers[b - 1] + 1;) ++b;
    complete_grains(st, straddlers[a], straddlers[b - 1] + std::size_t{1}, t.me, wall_contacts, wall_deepest);
  }
}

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

// A thread's runs of grains for the fused step: the grains of [0, n) for which ours(i), in
// order, cut into runs of at most kRunLength grains; each run waits for the pairs below the
// largest waits(i) (1 + the grain's last pair, 0 without pairs) of it and the runs before it. The
// list runs in cell order, so that is about one row of cells behind. A grain out of place (one
// reinserted on top since the grains were last reordered) would hold up every grain after it, so
// a grain that waits more than kLatePairs beyond the others is late: it gets a run of its own at
// the end (`late` lists them). On threads such a run goes after all the thread's pairs; on one
// thread, as soon as the grain's own last pair is done (compute_forces_impl).
template <class P>
template <class Ours, class Waits>
void SoftSphereBackend<P>::find_runs(std::vector<Run>& runs, std::vector<std::uint32_t>& late, std::size_t n,
                                     std::uint32_t first_pair, Ours ours, Waits waits) {
  constexpr std::uint32_t kLate = kLateRun;  // completed after all the thread's pairs
  runs.clear(), late.clear();
  std::uint32_t after = first_pair, begin = 0;  // the thread's pairs start at first_pair
  bool open = false;
  auto close = [&](std::size_t end) {
    if (open) runs.push_back({begin, static_cast<std::uint32_t>(end), after});
    open = false;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!ours(i)) {
      close(i);
      continue;
    }
    const std::uint32_t w = waits(i);
    if (w > after + kLatePairs) {
      close(i);
      late.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    if (open && i - begin == kRunLength) close(i);
    if (!open) begin = static_cast<std::uint32_t>(i), open = true;
    after = std::max(after, w);
  }
  close(n);
  for (const std::uint32_t i : late) runs.push_back({i, i + 1, kLate});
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

#include "engine/material_forces.h"  // the laws beyond the paper's: after the concepts above
