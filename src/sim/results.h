#pragma once
// Turning an ensemble into results: the averaged outlet profile with error bars, the discharge
// rate, and the provenance. Files are written atomically (temporary file, then rename), so an
// interrupted run never leaves a half-written result behind.
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/core/atomic_file.h"
#include "src/sim/ensemble.h"
#include "src/sim/scenario.h"

namespace silo {

struct ProfileRow {
  double x = 0, xhat = 0;
  double vy = 0, vy_stderr = 0;  // Eq. (5): each snapshot's mean over the bin's grains, then over snapshots; < 0 downwards
  double phi = 0, phi_stderr = 0;
  double samples = 0;  // grain-samples counted in the bin, all members
  double vy_pooled = NAN, vy_pooled_stderr = NAN;  // every grain-sample pooled (weights crowded snapshots more)
  // The errors over the members alone (one degree of freedom each for 2 members); the primary
  // errors above are over every member's time blocks (block_errors).
  double vy_member_stderr = NAN, phi_member_stderr = NAN;
};

struct MeanAndError {
  double mean = 0, stderr_ = 0;
};

// Standard error over members when there are several; over the time blocks of the single
// member otherwise. `method` says which.
// Mean and standard error of the mean of a set of estimates (NaNs, i.e. empty bins, skipped).
MeanAndError mean_and_error(const std::vector<double>& v);

// The errors of profile.csv and of the fits: the standard error over every member's kTimeBlocks
// time blocks, times sqrt(1 + 2 tau / T_block) for the correlation of adjacent blocks, tau the
// outlet velocity's autocorrelation time (the mean over the members that have a series).
struct BlockErrors {
  int members = 0, blocks = 0;  // blocks: all members' together
  double block_time = 0;        // the mean block's duration
  double tau = NAN;             // NAN: no series, the blocks are taken as independent
  double inflation = 1;
  std::string describe() const;
};
BlockErrors block_errors(const std::vector<MemberResult>& members);

struct ErrorMethod {
  bool over_members = true;
  int groups = 0;
  BlockErrors blocks;
  std::string describe() const;
};

ErrorMethod error_method(const EnsembleResult& e);
std::vector<ProfileRow> ensemble_profile(const Scenario& s, const EnsembleResult& e);
MeanAndError discharge_rate(const EnsembleResult& e);

// Autocorrelation times and block averages of each member's snapshot series (src/sim/time_series.h),
// and the discharge rate's error per cost: these members against one long run.
nlohmann::json time_series_summary(const Scenario& s, const EnsembleResult& e);

// The scenario's warnings, and each member whose filling reached filling.max_settle_time before
// it settled.
std::vector<std::string> run_warnings(const Scenario& s, const EnsembleResult& e);

nlohmann::json make_summary(const Scenario& s, const std::string& backend, const EnsembleResult& e, int threads);

std::string profile_csv(const std::vector<ProfileRow>& rows);

// The 2D field (x, y, v_x, v_y, |v|, phi, standard errors over members, samples), pooled over
// the members; "" when the scenario samples no field.
std::string field_csv(const Scenario& s, const EnsembleResult& e);

// The clogging protocol's avalanches, one row each (member, its index, start, duration, grains,
// pulses, the arch's size, span and apex); "" when the scenario runs no protocol.
std::string avalanches_csv(const Scenario& s, const EnsembleResult& e);
// Their counts and means, each member's first avalanche (set by the filling) left out.
nlohmann::json clogging_summary(const Scenario& s, const EnsembleResult& e);

}  // namespace silo
