#pragma once
// The statistics of clogging, from the avalanches of the clogging protocol (src/sim/clogging.h):
//  - per configuration: the mean avalanche size <s> (grains) with its standard error; the
//    exponential tail of the size distribution, P(S >= s) ~ exp(-(s - s_min) / s0) above its
//    median s_min (s0 the mean excess, its maximum-likelihood value, error s0 / sqrt(n)); the
//    probability that a grain passing the outlet clogs it, p = 1 / (<s> + 1), the geometric law's
//    (To, Lai & Pak 2001; Janda et al. 2008); the arches' spans;
//  - over the outlet width D: <s> against the two forms of the literature, a power-law divergence
//    at a critical width, <s> = A (D_c - D)^-gamma (To et al. 2001; Zuriguel et al. 2005), and
//    exp(C D^2) without one (Janda et al. 2008; Thomas & Durian 2015), each fitted to ln <s>, and
//    which the data prefer by Akaike's criterion (chi^2 + 2 k: the power law has one parameter more).
// Each member's first avalanche starts from the filling, not from a clog, and is left out.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/analysis/fit.h"

namespace silo {

struct SizeStatistics {
  long avalanches = 0;
  double mean = NAN, mean_error = NAN;
  double tail_from = NAN, tail_scale = NAN, tail_scale_error = NAN;  // s_min, s0
  long tail_avalanches = 0;
  double clog_probability = NAN, clog_probability_error = NAN;
  double mean_span = NAN, span_error = NAN;
};

SizeStatistics size_statistics(const std::vector<double>& sizes, const std::vector<double>& spans = {});

struct MeanSizeLaws {
  FitResult power_law;    // ln A - gamma ln(D_c - D)
  FitResult exponential;  // ln A + C D^2
  double aic_power_law = NAN, aic_exponential = NAN;
  std::string preferred;  // "power_law", "exponential", or "" (too few widths)
};

// From the widths, the mean sizes and their errors (at least 3 widths for the exponential, 4 for
// the power law).
MeanSizeLaws fit_mean_size(const std::vector<double>& widths, const std::vector<double>& means,
                           const std::vector<double>& errors);

// A clogging sweep's folder (or one run's): every configuration's avalanches.csv, its D and its
// obstacles from summary.json; the statistics above, as fits.json holds them.
nlohmann::json analyze_clogging(const std::string& dir);
std::string clogging_report(const nlohmann::json& analysis);

// Whether a results folder holds a clogging run or sweep (its scenario runs the protocol).
bool is_clogging_results(const std::string& dir);

}  // namespace silo
