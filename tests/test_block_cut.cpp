// The threads' cut of the pair blocks (engine/block_cut.h) balances time, not the model:
// each cut at the boundary nearest its share, a thread measured slower given less, a wild pace
// clamped, and any weights, paces or team sizes give a cut that covers every block once.
#include <random>

#include <doctest/doctest.h>

#include "engine/block_cut.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

using Cut = std::vector<std::size_t>;

TEST_CASE("block_cut_without_a_measured_pace_splits_the_model_s_weight_evenly") {
  CHECK(cut_blocks(std::vector<double>(10, 1.0), 2, {}, {}) == Cut{0, 5, 10});
  CHECK(cut_blocks(std::vector<double>(9, 1.0), 3, {}, {}) == Cut{0, 3, 6, 9});
  // A pace that is not positive (a thread that computed nothing) is no measurement.
  CHECK(cut_blocks(std::vector<double>(10, 1.0), 2, {0, 3, 10}, {0.0, 1.0}) == Cut{0, 5, 10});
}

TEST_CASE("block_cut_lies_at_the_block_boundary_nearest_each_share") {
  // Half of 8 is reached inside the heavy block: cutting below it gives the first thread 3 and
  // the second 5, cutting above it 6 and 2. Below is nearer.
  CHECK(cut_blocks({1, 1, 1, 3, 1, 1}, 2, {}, {}) == Cut{0, 3, 6});
  CHECK(cut_blocks({1, 1, 3, 1, 1, 1}, 2, {}, {}) == Cut{0, 3, 6});
}

TEST_CASE("block_cut_gives_a_thread_measured_three_times_slower_a_third_as_much") {
  // Twelve equal blocks cut in half last time; the second thread took 3x as long per unit of
  // weight. Balanced time: 8 blocks at pace 1 against 4 at pace 3.
  const Cut cut = cut_blocks(std::vector<double>(12, 1.0), 2, {0, 6, 12}, {1.0, 3.0});
  CHECK(cut == Cut{0, 8, 12});
  // The same on the other side.
  CHECK(cut_blocks(std::vector<double>(12, 1.0), 2, {0, 6, 12}, {3.0, 1.0}) == Cut{0, 4, 12});
  // Blocks beyond the last cut (the list grew) belong to the last thread's range.
  CHECK(cut_blocks(std::vector<double>(15, 1.0), 2, {0, 6, 12}, {1.0, 3.0}) == Cut{0, 9, 15});
}

TEST_CASE("block_cut_clamps_a_wild_pace_to_within_kPaceClamp_of_the_mean") {
  // The first thread had two blocks and took 1000x the other's pace per unit (a step lost to the
  // host). Unclamped, the other's ten blocks would weigh 10 against its 2000, and the cut would
  // leave it one block; clamped to mean / kPaceClamp, they weigh 1250 and it keeps two.
  CHECK(cut_blocks(std::vector<double>(12, 1.0), 2, {0, 2, 12}, {1000.0, 1.0}) == Cut{0, 2, 12});
}

TEST_CASE("block_cut_covers_every_block_once_in_order_for_any_weights_paces_and_teams") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.01, 10.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const std::size_t nb = rng() % 40, T = 1 + rng() % 8;
    std::vector<double> weight(nb);
    for (double& w : weight) w = u(rng);
    Cut last;
    std::vector<double> pace;
    if (trial % 2) {
      last = cut_blocks(weight, T, {}, {});
      for (std::size_t k = 0; k < T; ++k) pace.push_back(u(rng));
      if (trial % 4 == 1) weight.resize(nb + rng() % 5, 1.0);  // the list grew since
    }
    const Cut cut = cut_blocks(weight, T, last, pace);
    REQUIRE(cut.size() == T + 1);
    CHECK(cut.front() == 0);
    CHECK(cut.back() == weight.size());
    for (std::size_t k = 0; k < T; ++k) CHECK(cut[k] <= cut[k + 1]);
  }
}

TEST_SUITE_END();
