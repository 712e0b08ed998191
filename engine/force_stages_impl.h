#pragma once
// One force evaluation, stage by stage: the pairs found, each grain's walls, each grain
// completed as soon as its forces are.
// Part of engine/soft_sphere_backend_impl.h, which includes it after its own includes.
#include "engine/soft_sphere_backend.h"

namespace silo {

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

}  // namespace silo
