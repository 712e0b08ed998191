// The Box2D backend: Box2D's broadphase finds every pair that touches (against brute force, as
// grains move and jump), and the soft-sphere step on top of it is the native one (a binary
// collision is bit-identical; a small silo runs with every stability check passing).
#include <cmath>
#include <set>

#include <doctest/doctest.h>

#include "box2d_backend/box2d_backend.h"
#include "native_backend/native_backend.h"
#include "src/verify/crosscheck.h"
#include "src/sim/member_run.h"
#include "src/core/random.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

TEST_CASE("box2d_broadphase_finds_exactly_the_touching_pairs_as_grains_move") {
  Rng rng(3);
  const std::size_t n = 400;
  std::vector<double> x(n), y(n), r(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = rng.uniform(0, 20), y[i] = rng.uniform(0, 20), r[i] = rng.uniform(0.4, 0.55);
  Box2DPairs pairs;
  for (int step = 0; step < 60; ++step) {
    pairs.build(x.data(), y.data(), n, 2 * 0.55, 0, 20);
    std::set<std::pair<std::uint32_t, std::uint32_t>> found, truth;
    pairs.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) {
      if (std::hypot(x[j] - x[i], y[j] - y[i]) < r[i] + r[j]) found.insert({std::min(i, j), std::max(i, j)});
    });
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = i + 1; j < n; ++j)
        if (std::hypot(x[j] - x[i], y[j] - y[i]) < r[i] + r[j]) truth.insert({i, j});
    REQUIRE(found == truth);
    for (std::size_t i = 0; i < n; ++i) {  // small random moves, and now and then a jump
      x[i] += rng.uniform(-0.05, 0.05), y[i] += rng.uniform(-0.05, 0.05);
      if (rng.uniform() < 0.01) x[i] = rng.uniform(0, 20), y[i] = rng.uniform(0, 20);
    }
  }
  CHECK(pairs.pair_count() < 20 * n);  // pruned: the set does not grow without bound
}

TEST_CASE("box2d_backend_collides_a_pair_bit_for_bit_like_the_native_backend") {
  const std::vector<test::Disc> discs = {{-0.51, 0, 0.5, 0.1, 0, 0.5}, {0.31, 0.05, -0.5, 0, 2, 0.3}};
  ContactParams p;
  const BackendConfig cfg{p, p, 1, 1e-4, Effects{}, {}};
  NativeBackend a(test::grains(discs), cfg, {{{-5, -1}, {5, -1}}}, nullptr);
  Box2DBackend b(test::grains(discs), cfg, {{{-5, -1}, {5, -1}}}, nullptr);
  a.advance(500), b.advance(500);
  CHECK(b.name() == "box2d");
  CHECK(a.state().x == b.state().x);
  CHECK(a.state().vx == b.state().vx);
  CHECK(a.state().omega == b.state().omega);
}

TEST_CASE("a_small_silo_runs_on_the_box2d_backend_with_every_check_passing") {
  const Scenario s = parse_scenario("{}", "small.json",
                                    {"silo.width=12", "silo.outlet.width=5", "grains.count=200", "ensemble.members=1",
                                     "filling.max_settle_time=1", "time.transient=0.5", "time.duration=1"});
  MemberRun run(s, "box2d", 0);
  REQUIRE(run.run(RunControl{}));
  CHECK(run.backend().name() == "box2d");
  CHECK(run.result().lost == 0);
  CHECK(run.result().total().discharged > 0);
}

TEST_CASE("the_crosscheck_criterion_accepts_noise_and_rejects_a_shift") {
  // Two synthetic profiles of 20 bins with unit standard errors: identical, then shifted by 3 sigma.
  std::vector<ProfileRow> a(20), b(20);
  for (std::size_t k = 0; k < 20; ++k) {
    a[k].vy = b[k].vy = -static_cast<double>(k), a[k].phi = b[k].phi = 0.8;
    a[k].vy_stderr = b[k].vy_stderr = a[k].phi_stderr = b[k].phi_stderr = 1 / std::sqrt(2.0);  // combined: 1
    a[k].xhat = b[k].xhat = 0.1 * static_cast<double>(k);
  }
  const MeanAndError rate{10, 0.5};
  const Comparison same = compare_profiles(a, rate, b, rate);
  CHECK(same.agree);
  CHECK(same.dof == 40);
  CHECK(same.chi2_per_dof == 0);
  for (auto& r : b) r.vy += 3;
  const Comparison shifted = compare_profiles(a, rate, b, rate);
  CHECK_FALSE(shifted.agree);
  CHECK(shifted.chi2_per_dof == doctest::Approx(4.5));  // half the values shifted by 3: 9 / 2
  CHECK(std::fabs(shifted.worst_z) == doctest::Approx(3));
  CHECK_FALSE(compare_profiles(a, rate, a, MeanAndError{15, 0.5}).agree);  // the discharge rates differ by 7 sigma
}

TEST_CASE("crosscheck_without_error_bars_agrees_only_on_equal_values") {
  std::vector<ProfileRow> a(10), b(10);
  for (std::size_t k = 0; k < 10; ++k) {
    a[k].vy = b[k].vy = -1, a[k].phi = b[k].phi = 0.8, a[k].xhat = b[k].xhat = 0.1 * static_cast<double>(k);
    a[k].vy_stderr = b[k].vy_stderr = a[k].phi_stderr = b[k].phi_stderr = 0.1;
  }
  const MeanAndError exact{10, 0};
  CHECK(compare_profiles(a, exact, b, exact).rate_z == 0);
  const Comparison rates = compare_profiles(a, exact, b, MeanAndError{10.001, 0});
  CHECK(std::isinf(rates.rate_z));  // not 0: nothing but a real difference can make two exact rates differ
  CHECK_FALSE(rates.agree);
  a[3].vy_stderr = b[3].vy_stderr = 0, b[3].vy = -1.01;
  const Comparison bins = compare_profiles(a, exact, b, exact);
  CHECK(bins.exact_differences == 1);
  CHECK_FALSE(bins.agree);
  b[3].vy = -1;  // equal values without errors are no evidence either way
  CHECK(compare_profiles(a, exact, b, exact).agree);
}

TEST_SUITE_END();
