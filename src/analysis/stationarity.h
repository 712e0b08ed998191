#pragma once
// Whether a member's sampling window is in steady state, decided by its own series (the outlet
// velocity and the discharge, recorded from the outlet's opening):
//  - MSER-5 (White 1997): the truncation point d* that minimises the squared standard error of
//    the mean of what is left, on batch means of 5 points; a d* past the transient says the
//    steady state began inside the sampling window;
//  - Geweke's z: the mean of the window's first 10% against its last 50%, each with its
//    autocorrelated standard error; |z| > 3 says the window drifts.
#include <vector>

#include <nlohmann/json.hpp>

namespace silo {

// The index (in points of x) where MSER-5 would start the steady state.
long mser5_truncation(const std::vector<double>& x);
// (mean of the first `first` fraction - mean of the last `last` fraction) / their combined error.
double geweke_z(const std::vector<double>& x, double first = 0.1, double last = 0.5);

struct MemberStationarity {
  int member = 0;
  double transient = 0;            // time units from opening to the start of sampling
  double mser_start_vy = 0;        // MSER-5's steady-state start, time units from opening
  double mser_start_discharge = 0;
  double geweke_z_vy = 0, geweke_z_discharge = 0;
  bool stationary = true;          // MSER starts within the transient and |z| <= 3 for both series
  nlohmann::json to_json() const;
};

// transient_* every `transient_dt`, then sampling_* every `sampling_dt` time units.
MemberStationarity member_stationarity(int member, const std::vector<double>& transient_vy,
                                       const std::vector<double>& transient_discharged, double transient_dt,
                                       const std::vector<double>& sampling_vy, const std::vector<double>& sampling_discharged,
                                       double sampling_dt);

}  // namespace silo
