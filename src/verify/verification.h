#pragma once
// The oblique disc-wall impact swept over the angle of incidence: the DEM (an explicit scene
// run by the chosen backend) against the analytic reference of src/impact_theory.h.
// Used by `silo verify` (CSV and gnuplot figure) and by tests/test_verification.cpp.
#include <string>
#include <vector>

#include "src/sim/scenario.h"

namespace silo {

struct ObliquePoint {
  double angle_deg = 0;   // from the wall normal
  double slip_in = 0;     // u_t0 / v_n: incoming slip at the contact point over the normal speed
  double vt_dem = 0, vt_theory = 0;      // rebound tangential velocity of the centre / v_n
  double spin_dem = 0, spin_theory = 0;  // rebound R omega / v_n
  double vn_dem = 0, vn_theory = 0;      // rebound normal velocity / v_n (= e_n)
  bool sliding = false;   // theory: the Coulomb cap held for the whole contact
};

// `base` is a scene with one grain approaching its first wall; its normal speed is kept and the
// tangential speed set to v_n tan(angle) for each angle.
std::vector<ObliquePoint> oblique_impact_sweep(const Scenario& base, const std::string& backend,
                                               const std::vector<double>& angles_deg);

std::string oblique_csv(const std::vector<ObliquePoint>& points);

// The theory alone on a fine grid of incoming slip u_t0 / v_n (for the figure's curves):
// CSV slip_in,vt_change,spin (both over v_n), sliding_theory.
std::string oblique_theory_csv(const Scenario& base, double max_slip, int points);

}  // namespace silo
