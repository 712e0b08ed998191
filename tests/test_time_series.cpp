// The error bar of one run's time average: for an AR(1) series, whose autocorrelation time is
// known, (1 + a) / (2 (1 - a)) snapshots, the estimate finds it, the block averages reach a
// plateau at the corrected standard error, and an uncorrelated series gives tau = 1/2.
#include <cmath>

#include <doctest/doctest.h>

#include "src/core/random.h"
#include "src/sim/time_series.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

std::vector<double> ar1(double a, long n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> x(static_cast<std::size_t>(n));
  double v = 0;
  for (long i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = v = a * v + rng.normal();
  return x;
}

}  // namespace

TEST_CASE("autocorrelation_time_of_an_ar1_series_is_found_and_block_averages_plateau_at_its_error") {
  const double a = 0.9, tau_true = (1 + a) / (2 * (1 - a));  // 9.5 snapshots
  const SeriesStatistics st = series_statistics(ar1(a, 200000, 3));
  INFO("tau " << st.tau << " (true " << tau_true << "), window " << st.window);
  CHECK(st.tau == doctest::Approx(tau_true).epsilon(0.1));
  CHECK(st.stderr_ > 3 * st.stderr_naive);  // sqrt(2 tau) = 4.4 times the naive error
  // Blocks much longer than tau: the plateau, within the scatter of its few blocks.
  const BlockLevel& long_blocks = st.levels[st.levels.size() - 4];
  CHECK(long_blocks.block > 50 * tau_true);
  CHECK(long_blocks.stderr_ == doctest::Approx(st.stderr_).epsilon(0.3));
  // b = 1: the naive error (with the n - 1 of the sample variance).
  const double n = static_cast<double>(st.samples);
  CHECK(st.levels.front().stderr_ == doctest::Approx(st.stderr_naive * std::sqrt(n / (n - 1))).epsilon(1e-9));
}

TEST_CASE("an_uncorrelated_series_has_autocorrelation_time_one_half") {
  const SeriesStatistics st = series_statistics(ar1(0.0, 100000, 4));
  CHECK(st.tau == doctest::Approx(0.5).epsilon(0.1));
  CHECK(st.effective_samples == doctest::Approx(100000).epsilon(0.1));
  CHECK(st.stderr_ == doctest::Approx(st.stderr_naive).epsilon(0.1));
}

TEST_SUITE_END();
