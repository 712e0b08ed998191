#pragma once
// A member-level comparison of two ensembles. Each member is one vector (its outlet v_y and phi
// per bin, and its discharge rate), so the correlations between bins, and between v_y and phi,
// stay inside the members and the test assumes nothing about them:
//   T = sum over coordinates of (mean_a - mean_b)^2 / (var (1 / n_a + 1 / n_b)),
// var the pooled members' variance, which no relabelling changes; its null distribution from
// relabelling members
// (independent ensembles: every split of the pooled members, or 20000 random ones) or from
// flipping the signs of the member differences (paired ensembles, same seeds).
// Beside it, the minimum detectable difference at 80% power and 5% false alarms (two-sided
// t-test quantiles) for the discharge rate and for the outlet means of v_y and phi.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace silo {

struct MemberTest {
  bool paired = false;
  double statistic = 0;      // T observed
  double p_value = 1;        // P(T >= T observed) under "same distribution"
  double smallest_p = 1;     // the smallest p these member counts can give: above 0.05, no difference is detectable
  long relabellings = 0;
  bool exhaustive = false;   // every relabelling counted, not a random sample
  int coordinates = 0;
  nlohmann::json to_json() const;
};

// a[k], b[k]: member k's vector; NaN coordinates (a bin empty in some member) are left out.
MemberTest member_test(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b, bool paired,
                       std::uint64_t seed = 12345);

// The smallest true difference of the means of x and y that a two-sided test at 5% finds with
// 80% probability, relative to |mean of x|: (t_0.975 + t_0.80) x SE(difference) / |mean x|.
double minimum_detectable_relative(const std::vector<double>& x, const std::vector<double>& y, bool paired);

}  // namespace silo
