#pragma once
// The step's integrator: velocity Verlet's half kicks and drift, fused into one pass over the
// grains where it can be, and advance_impl, which runs the steps and their checks.
// Part of engine/soft_sphere_backend_impl.h, which includes it after its own includes.
#include "engine/soft_sphere_backend.h"

namespace silo {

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

}  // namespace silo
