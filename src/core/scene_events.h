#pragma once
// What the silo scene does to grains between integrator steps, shared by every backend:
//  - reinsertion: a grain below y = -h_e re-enters on top at a random x with the same velocity
//    (paper Sec. II), just above the highest grain of its column, so it overlaps nothing; with
//    effects.reinsertion off it is removed from the state instead (the silo drains);
//  - discharge counting: net number of grains crossing y = 0 downwards over the outlet;
//  - loss detection: a grain whose centre crosses a side wall, or the base outside the outlet,
//    went through a wall: a numerical failure; the first one is recorded for the diagnostic;
//  - an optional speed limit (relaxing an overlapping filling, like LAMMPS' fix nve/limit).
// The backend calls after_drift() once per step, after positions are updated and before forces
// (or its two halves, below).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/checkpoint.h"
#include "src/core/grain_state.h"
#include "src/core/random.h"
#include "src/core/silo_geometry.h"

namespace silo {

struct GrainLoss {
  std::uint32_t grain = 0;
  double x = 0, y = 0;
  std::string through;  // "the base", "the left wall", "the right wall"
};

class SceneEvents {
 public:
  // `reinsert` false (effects.reinsertion off): grains below -h_e are removed instead.
  SceneEvents(const SiloGeometry& g, double reinsert_below, double dt, double gravity, std::uint64_t seed,
              bool reinsert = true)
      : geom_(g), reinsert_below_(reinsert_below), dt_(dt), gravity_(gravity), reinsert_(reinsert), rng_(seed) {}

  void after_drift(GrainState& s);
  // after_drift() in two halves, for a backend that scans the grains itself while they are in
  // cache (engine/soft_sphere_backend_impl.h): it tests each range of grains it drifted
  // with any_needs_handling() and, where that says maybe, each grain with needs_handling(); then
  // hands the grains found, in ascending order, to handle_found(). The same grains, handled in
  // the same order, as after_drift().
  bool needs_handling(const GrainState& s, std::size_t i) const;
  // Whether any grain of [i0, i1) may need handling: a superset test without branches, so that
  // the scan vectorises (a scan of every grain each step is a visible share of a step).
  bool any_needs_handling(const GrainState& s, std::size_t i0, std::size_t i1) const {
    return may_need_handling(extremes(s, i0, i1));
  }
  // The three extremes that test works from, each folded over ranges with fold(): the lowest y,
  // the smallest |y| - |dt v_y|, the largest |x| + |dt v_x|.
  struct Extremes {
    double lowest_y = INFINITY, nearest_base = INFINITY, outermost = -INFINITY;
    void fold(const Extremes& e) {
      lowest_y = std::min(lowest_y, e.lowest_y), nearest_base = std::min(nearest_base, e.nearest_base);
      outermost = std::max(outermost, e.outermost);
    }
  };
  Extremes extremes(const GrainState& s, std::size_t i0, std::size_t i1) const;
  bool may_need_handling(const Extremes& e) const;
  // Whether handling a grain at height y moves it (reinsertion) or removes it. The other events
  // only count and record: they read the grain and change nothing.
  bool moves(double y) const { return y < -reinsert_below_; }
  // Whether some grain may be moved or removed after one more step in which none drifts farther
  // than `drift`, from the extremes of every grain now: false rules it out (a sweep of two
  // steps, engine/soft_sphere_backend_impl.h, needs to know before it starts).
  bool may_move_grains_after(const Extremes& e, double drift) const {
    return !(e.lowest_y - (drift + 1e-12 * (1 + std::fabs(e.lowest_y))) >= -reinsert_below_);
  }
  void handle_found(GrainState& s, const std::vector<std::size_t>& found);
  // With a speed limit, velocities change between the scan and the handling: after_drift() only.
  bool limits_speed() const { return speed_limit_ > 0; }

  // Threads for the scan over the grains (the events themselves are handled in grain order, on
  // one thread: the same results for any count).
  void set_threads(int threads) { threads_ = threads; }

  // Speeds (of the half-step velocities) are clipped to this after each drift; 0: no limit.
  void set_speed_limit(double v) { speed_limit_ = v; }

  long reinserted = 0;
  long removed = 0;                // without reinsertion
  long lost = 0;
  long discharged = 0;             // net downward crossings of y = 0 over the outlet
  double energy_added = 0;  // by the scene: reinsertion (m g dy), the clogging protocol's pulses (m dv^2 / 2)
  GrainLoss first_loss;            // valid when lost > 0

  void save(CheckpointWriter& w) const;
  void load(CheckpointReader& r);

 private:
  static constexpr std::size_t kScanBlock = 256;  // grains per block of the scan
  void handle(GrainState& s, std::size_t i);
  void remove_leaving_and_limit_speed(GrainState& s, std::size_t n);
  void reinsert(GrainState& s, std::size_t i);
  void record_loss(const GrainState& s, std::size_t i, const char* through);

  SiloGeometry geom_;
  double reinsert_below_;
  double dt_;
  double gravity_;
  bool reinsert_;
  double speed_limit_ = 0;
  std::vector<std::size_t> leaving_;  // scratch: grains to remove this step
  std::vector<std::vector<std::size_t>> found_;  // scratch: per thread, the grains to handle
  int threads_ = 1;
  Rng rng_;
};

}  // namespace silo
