#pragma once
// How `silo analyze` reads and fits the outlet profiles. Each choice is an option, recorded in
// fits.json; the defaults are the paper's reading, and `silo analyze --compare` reports the
// effect of each alternative beside them (conventions.md).
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace silo {

struct Conventions {
  // s = 0: which bins next to the wall the fits leave out. The paper: the points "up to the
  // distance of one mean particle diameter from the side wall", so the bin on the wall and the
  // bin centred 1 d from it (up_to_1d); or only those nearer than 1 d (nearer_than_1d).
  enum class WallRule { up_to_1d, nearer_than_1d } wall_rule = WallRule::up_to_1d;
  // Eq. (5): a bin's velocity is each snapshot's mean over the grains in it, then averaged over
  // the snapshots (snapshot_mean); or every grain-sample pooled (pooled).
  enum class BinVelocity { snapshot_mean, pooled } bin_velocity = BinVelocity::snapshot_mean;
  // The fit weights: standard errors over every member's time blocks, corrected for the blocks'
  // correlation through the autocorrelation time (blocks); over the members alone (members); or
  // none, the covariance then scaled by the residuals (unweighted).
  enum class Weights { blocks, members, unweighted } weights = Weights::blocks;
  // Scale the parameter covariance by chi^2/dof also when it is below 1 (shrinking the errors).
  bool shrink_covariance = false;
  // Carry phi0's own error into the solid-fraction parameters (Eqs. 11, 12).
  bool phi0_error = true;
  // The bins that straddle an outlet corner, half over the base, and holding fewer samples:
  // fitted like the others (keep), or left out of every fit (drop). The paper does not say.
  enum class CornerBins { keep, drop } corner_bins = CornerBins::keep;
  // phi0, the solid fraction the profiles are scaled by: at the outlet centre, interpolated
  // between the two central bins (centre), or the profile's highest bin in the outlet (peak).
  enum class Phi0 { centre, peak } phi0 = Phi0::centre;
  // Members the stationarity test flags: kept (all), or left out of the profiles (steady).
  enum class Members { all, steady } members = Members::all;

  nlohmann::json to_json() const;
  std::string describe() const;  // one line
};

// The default and, one at a time, each alternative, with a short label.
struct ConventionVariant {
  std::string label;
  Conventions conventions;
  // A reading the paper leaves open (its fit weights, the corner bins, the s = 0 wall rule,
  // phi0's definition): its shift is a systematic uncertainty, grouped by `reading`.
  std::string reading;  // "" : not a reading of the paper (an error convention, or a data decision)
};
std::vector<ConventionVariant> convention_variants();

// Names as the command line and fits.json spell them: "up_to_1d", "pooled", ...
const char* name_of(Conventions::WallRule r);
const char* name_of(Conventions::BinVelocity v);
const char* name_of(Conventions::Weights w);
const char* name_of(Conventions::CornerBins c);
const char* name_of(Conventions::Phi0 p);
const char* name_of(Conventions::Members m);

}  // namespace silo
