#pragma once
// The outlet profile: Heaviside coarse-graining in bins of width w (paper Sec. II, Eqs. 5-6).
// A grain belongs to a bin when |x_i - x_b| <= w/2 and |y_i - y_b| <= w/2; the bin's velocity is
// the mean of its grains' velocities, its solid fraction the sum of their disc areas over w^2.
// Bins within w/2 of a boundary keep the area w^2: their window is shifted to lie inside the silo
// (against a side wall in x; against the base in y where the bin is not over the outlet).
//
// Bin centres are spaced by w starting at the outlet's left corner, so bins sit on both corners
// (xhat = -1 and +1) and on the centre when D/w is even; they span the whole silo width.
//
// Time averaging, two readings of Eq. (5), both accumulated: the paper's takes each snapshot's
// mean over the grains in the bin and averages those over the snapshots where the bin holds a
// grain (sum_mean_vy / occupied); the pooled one divides all grains' v_y by all grains counted
// (sum_vy / count). phi = mean over snapshots. Accumulators are kept per time block, for errors.
#include <vector>

#include "src/core/grain_state.h"
#include "src/sim/scenario.h"
#include "src/core/silo_geometry.h"

namespace silo {

struct ProfileBin {
  double x = 0;  // centre
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;  // window (area w^2)
};

struct ProfileSums {
  std::vector<double> sum_vy;   // per bin, over snapshots and grains
  std::vector<double> count;    // grains counted per bin, over snapshots
  std::vector<double> sum_phi;  // per bin, over snapshots
  std::vector<double> sum_mean_vy;  // per bin: sum over snapshots of that snapshot's mean v_y
  std::vector<double> occupied;     // per bin: snapshots with at least one grain in the bin
  long snapshots = 0;
  double discharged = 0;  // grains through y = 0 during this block
  double duration = 0;    // simulated time of this block

  void resize(std::size_t bins) {
    sum_vy.assign(bins, 0);
    count.assign(bins, 0);
    sum_phi.assign(bins, 0);
    sum_mean_vy.assign(bins, 0);
    occupied.assign(bins, 0);
  }
  void add(const ProfileSums& o);
};

class OutletProfile {
 public:
  OutletProfile(const Scenario& s, const SiloGeometry& g);

  // Adds one snapshot to `sums` (sized with bins().size()).
  void sample(const GrainState& state, ProfileSums& sums) const;

  const std::vector<ProfileBin>& bins() const { return bins_; }

 private:
  std::vector<ProfileBin> bins_;
  double w_;
  double first_center_;
  double y_band_lo_, y_band_hi_;  // union of the bins' y windows
  bool phi_by_area_ = false;      // sampling.phi_kernel = area
};

}  // namespace silo
