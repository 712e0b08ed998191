// The cross-check's member-level test and its minimum detectable difference: right-sized false
// alarms when both sides come from one distribution, a real shift found, the exact number of
// relabellings and the smallest p they allow, no false confidence from correlated coordinates,
// and the detectable difference of a t-test at 80% power.
#include <cmath>

#include <doctest/doctest.h>

#include "src/core/random.h"
#include "src/verify/member_test.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;

namespace {

// n members of `dim` coordinates: independent normal noise, plus `shift` on every coordinate;
// `copies` > 1 repeats each coordinate (perfectly correlated bins).
std::vector<std::vector<double>> members(int n, int dim, double shift, Rng& rng, int copies = 1) {
  std::vector<std::vector<double>> m;
  for (int k = 0; k < n; ++k) {
    std::vector<double> v;
    for (int j = 0; j < dim; ++j) {
      const double x = 10 + shift + rng.normal();
      for (int c = 0; c < copies; ++c) v.push_back(x);
    }
    m.push_back(v);
  }
  return m;
}

}  // namespace

TEST_CASE("member_test_false_alarms_at_5_percent_stay_near_5_percent") {
  Rng rng(5);
  int rejected = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) rejected += member_test(members(6, 5, 0, rng), members(6, 5, 0, rng), false, 77 + t).p_value < 0.05;
  INFO(rejected << " of " << trials << " rejected");
  CHECK(rejected >= 3);   // binomial(200, 0.05): 10 expected, 3..19 holds 99.8%
  CHECK(rejected <= 19);
}

TEST_CASE("member_test_finds_a_shift_and_counts_its_relabellings_exactly") {
  Rng rng(6);
  const MemberTest shifted = member_test(members(8, 5, 0, rng), members(8, 5, 1.5, rng), false);
  CHECK(shifted.p_value < 0.01);
  CHECK(shifted.exhaustive);
  CHECK(shifted.relabellings == 12870);  // choose(16, 8)
  const MemberTest four = member_test(members(4, 3, 0, rng), members(4, 3, 0, rng), false);
  CHECK(four.relabellings == 70);
  CHECK(four.smallest_p == doctest::Approx(2.0 / 70));
  const MemberTest paired = member_test(members(4, 3, 0, rng), members(4, 3, 0, rng), true);
  CHECK(paired.relabellings == 16);
  CHECK(paired.smallest_p == doctest::Approx(0.125));  // 4 paired members can never reject at 5%
  const MemberTest two = member_test(members(2, 3, 0, rng), members(2, 3, 5, rng), false);
  CHECK(two.smallest_p > 0.05);
}

TEST_CASE("member_test_is_not_fooled_by_correlated_coordinates") {
  // The same members with each coordinate repeated 10 times: a bin-by-bin chi2 would count ten
  // times the evidence; relabelling whole members gives the same p.
  Rng r1(8), r2(8);
  const auto a1 = members(6, 4, 0, r1), b1 = members(6, 4, 0.8, r1);
  const auto a10 = members(6, 4, 0, r2, 10), b10 = members(6, 4, 0.8, r2, 10);
  const MemberTest one = member_test(a1, b1, false), ten = member_test(a10, b10, false);
  INFO("p " << one.p_value << " against " << ten.p_value);
  CHECK(ten.coordinates == 10 * one.coordinates);
  CHECK(ten.p_value == doctest::Approx(one.p_value));
}

TEST_CASE("the_minimum_detectable_difference_is_the_t_tests_at_80_percent_power") {
  Rng rng(9);
  std::vector<double> x, y;
  for (int k = 0; k < 2000; ++k) x.push_back(100 + 5 * rng.normal()), y.push_back(100 + 5 * rng.normal());
  // Large samples: (1.96 + 0.84) x 5 sqrt(2 / 2000) / 100.
  CHECK(minimum_detectable_relative(x, y, false) == doctest::Approx(2.80 * 5 * std::sqrt(2.0 / 2000) / 100).epsilon(0.05));
  // Few samples cost more than their standard error: t quantiles at 3 degrees of freedom.
  const std::vector<double> a{99, 101, 100, 102}, b{100, 98, 101, 99};
  const double few = minimum_detectable_relative(a, b, false);
  const double se = std::sqrt((1.6667 + 1.6667) / 4);
  CHECK(few > 2.80 * se / 100.5);
  CHECK(few < 5 * se / 100.5);
}

TEST_SUITE_END();
