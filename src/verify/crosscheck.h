#pragma once
// The cross-check harness: the same scenario on two backends (or two variants), compared
// statistically. For each outlet bin, z = (a - b) / sqrt(se_a^2 + se_b^2) for v_y and phi; the
// discharge rate likewise. Criterion (stated in the report): the backends agree when chi^2 per
// degree of freedom over all bins is below 1 + 3 sqrt(2 / dof) (3 sigma of the chi^2
// distribution) and |z| of the discharge rate is below 3.
// Error bars are the ensemble's (standard error over members); with one member they come from
// time blocks and are too small, so the harness wants at least 2 members.
// Beside the verdict, the size of the difference in physical units: the discharge rate's
// relative difference and the root-mean-square difference of v_y and phi over the outlet bins
// (|xhat| <= 1). For a rigid solver against the soft-sphere reference that distance is the
// result (they are different models; no verdict is given).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/sim/results.h"

namespace silo {

struct Comparison {
  int dof = 0;
  double chi2_per_dof = 0;
  double worst_z = 0;
  std::string worst_bin;  // "vy at xhat = ..." or "phi at xhat = ..."
  double rate_z = 0;                    // +-inf: the rates differ and neither has an error bar
  int exact_differences = 0;            // bins that differ where both errors are 0: no noise explains them
  double threshold = 0;
  bool agree = false;
  double rate_relative_difference = 0;  // (b - a) / a
  double vy_rms_difference = 0;         // over the outlet bins
  double vy_rms_relative = 0;           // ... divided by the rms of a's v_y there
  double phi_rms_difference = 0;
  double phi_rms_relative = 0;
  nlohmann::json to_json() const;
};

Comparison compare_profiles(const std::vector<ProfileRow>& a, const MeanAndError& rate_a, const std::vector<ProfileRow>& b,
                            const MeanAndError& rate_b);

}  // namespace silo
