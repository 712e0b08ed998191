// The steady-state checks of a member's series: MSER-5 puts the steady state's start after a
// decaying transient and near 0 for a stationary series; Geweke's z stays small for a
// stationary series and grows for a drifting one; a member is flagged when either says so.
#include <cmath>

#include <doctest/doctest.h>

#include "src/analysis/stationarity.h"
#include "src/core/random.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;

namespace {

// AR(1) noise (tau ~ 5 points) about `level(i)`.
template <class Level>
std::vector<double> series(long n, std::uint64_t seed, Level level) {
  Rng rng(seed);
  std::vector<double> x(static_cast<std::size_t>(n));
  double v = 0;
  for (long i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = level(i) + (v = 0.8 * v + 0.6 * rng.normal());
  return x;
}

}  // namespace

TEST_CASE("mser5_starts_the_steady_state_after_a_decaying_transient_and_near_zero_without_one") {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const auto flat = series(3000, seed, [](long) { return 1.0; });
    const auto decaying = series(3000, seed, [](long i) { return 1.0 + 10 * std::exp(-static_cast<double>(i) / 100); });
    INFO("seed " << seed << ": flat " << mser5_truncation(flat) << ", decaying " << mser5_truncation(decaying));
    CHECK(mser5_truncation(flat) < 200);
    // The excess 10 e^(-i/100) falls to the noise's spread (1) at i = 230: MSER cuts about there,
    // never while the excess is still over twice the noise (i < 150), never far beyond.
    CHECK(mser5_truncation(decaying) > 150);
    CHECK(mser5_truncation(decaying) < 600);
  }
}

TEST_CASE("geweke_z_is_small_for_a_stationary_window_and_large_for_a_drifting_one") {
  int large = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const double z = geweke_z(series(4000, seed, [](long) { return 0.0; }));
    large += std::fabs(z) > 3;
    // A drift of twice the noise's spread across the window.
    const double drift = geweke_z(series(4000, seed + 100, [](long i) { return static_cast<double>(i) / 2000; }));
    INFO("seed " << seed << ": z " << z << ", drifting " << drift);
    CHECK(std::fabs(drift) > 3);
  }
  CHECK(large <= 1);  // |z| > 3 by chance: 0.3% of windows
}

TEST_CASE("a_member_is_flagged_when_its_transient_is_too_short_or_its_window_drifts") {
  const auto steady = series(600, 7, [](long) { return -5.0; });
  const auto quick = series(300, 8, [](long i) { return -5.0 + 3 * std::exp(-static_cast<double>(i) / 20); });
  const MemberStationarity ok = member_stationarity(0, quick, quick, 0.1, steady, steady, 0.1);
  INFO(ok.to_json().dump());
  CHECK(ok.stationary);
  CHECK(ok.transient == doctest::Approx(30));
  // A transient of 10 time units, too short for a relaxation over 15: the window starts with it.
  auto relaxing = [](double t0) {
    return [t0](long i) { return -5.0 + 3 * std::exp(-(t0 + static_cast<double>(i)) / 150); };
  };
  const auto short_transient = series(100, 9, relaxing(0));
  const auto still_relaxing = series(600, 10, relaxing(100));
  const MemberStationarity late = member_stationarity(1, short_transient, short_transient, 0.1, still_relaxing, still_relaxing, 0.1);
  INFO(late.to_json().dump());
  CHECK_FALSE(late.stationary);
  CHECK(late.mser_start_vy > late.transient + 5);
}

TEST_SUITE_END();
