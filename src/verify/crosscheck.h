#pragma once
// The cross-check harness's bin-by-bin comparison: the same scenario on two backends (or two
// variants). For each outlet bin, z = (a - b) / sqrt(se_a^2 + se_b^2) for v_y and phi; the
// discharge rate likewise; chi^2 per degree of freedom against 1 + 3 sqrt(2 / dof). It treats
// the bins as independent, which they are not, so the verdict is the member-level test
// (member_test.h); this stays as a description, with the worst bin. A difference where both
// errors are 0 disagrees.
// Beside it, the size of the difference in physical units: the discharge rate's relative
// difference and the root-mean-square difference of v_y and phi over the outlet bins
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
