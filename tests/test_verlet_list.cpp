// The Verlet list misses no contact: in a flowing silo (grains reinserted, reordered every 100
// steps) and in a deep static pile, the contacts the native backend finds at every step are
// exactly those of an O(N^2) search at the same positions; and it rebuilds far less often than
// every step.
#include <cmath>
#include <random>

#include <doctest/doctest.h>

#include "native_backend/verlet_list.h"
#include "src/sim/member_run.h"
#include "src/sim/scenario.h"
#include "src/core/silo_geometry.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

// Grain-grain contacts by brute force, and grain-wall contacts against every segment.
long brute_force_contacts(const GrainState& s, const std::vector<WallSegment>& walls) {
  long n = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i], d2 = dx * dx + dy * dy;
      const double reach = s.radius[i] + s.radius[j];
      if (d2 < reach * reach && d2 != 0) ++n;
    }
    for (const auto& w : walls) {
      const Vec2 ab = w.b - w.a, p{s.x[i], s.y[i]};
      const double t = std::clamp(dot(p - w.a, ab) / dot(ab, ab), 0.0, 1.0);
      const Vec2 d = (w.a + t * ab) - p;
      const double d2 = dot(d, d);
      if (d2 < s.radius[i] * s.radius[i] && d2 != 0) ++n;
    }
  }
  return n;
}

void check_every_step(const Scenario& s, bool open, long settle_steps, long checked_steps) {
  SiloSetup silo = make_silo(s, "native", 7);
  Backend& b = *silo.backend;
  b.advance(settle_steps);
  const auto walls = silo.geometry.walls(!open);
  if (open) b.set_walls(walls);
  long mismatches = 0;
  for (long k = 0; k < checked_steps; ++k) {
    b.advance(1);
    if (b.contact_count() != brute_force_contacts(b.state(), walls)) ++mismatches;
  }
  CHECK(mismatches == 0);
}

}  // namespace

TEST_CASE("the_verlet_list_finds_every_contact_of_a_flowing_silo_at_every_step") {
  const Scenario s = parse_scenario("{}", "flow.json", {"silo.width=12", "silo.outlet.width=4", "grains.count=300"});
  check_every_step(s, true, 5000, 1500);  // 15 reorderings, grains reinserted
}

TEST_CASE("the_verlet_list_finds_every_contact_of_a_static_pile_at_every_step") {
  const Scenario s = parse_scenario("{}", "pile.json", {"silo.width=10", "silo.outlet.width=3", "grains.count=400"});
  check_every_step(s, false, 20000, 600);
}

TEST_CASE("the_verlet_list_rebuilds_only_when_a_grain_moved_half_the_skin") {
  VerletList v;
  std::vector<double> x = {0, 1.05, 5}, y = {0, 0, 0};
  v.build(x.data(), y.data(), 3, 1.1, -1, 6);
  CHECK(v.rebuilds() == 1);
  CHECK(v.pair_count() == 1);  // (0, 1) within 1.1 + skin; 2 is far
  x[2] -= 0.99 * VerletList::kSkin / 2;
  v.build(x.data(), y.data(), 3, 1.1, -1, 6);
  CHECK(v.rebuilds() == 1);  // no grain moved more than skin / 2
  x[2] -= 0.02 * VerletList::kSkin / 2;
  v.build(x.data(), y.data(), 3, 1.1, -1, 6);
  CHECK(v.rebuilds() == 2);
  v.invalidate();
  v.build(x.data(), y.data(), 3, 1.1, -1, 6);
  CHECK(v.rebuilds() == 3);
}

// Reordering the grains renames the list instead of rebuilding it. The renamed list must be,
// pair for pair, what a rebuild from the reference positions in the new order gives: a resumed
// run rebuilds it so (VerletList::load), and must take the same steps. Checked on one strip and
// on strips of 8 cells across a wide box (pairs across the strips' edges last in each block),
// on one thread and two.
TEST_CASE("a_renumbered_verlet_list_is_the_list_a_rebuild_in_the_new_order_gives") {
  std::mt19937 rng(11);
  struct Case {
    int strip;
    double width;
    int threads;
  };
  for (const Case c : {Case{1024, 20.0, 1}, Case{8, 120.0, 1}, Case{8, 120.0, 2}}) {
    const int strip = c.strip, threads = c.threads;
    const double width = c.width;
    CAPTURE(strip);
    CAPTURE(threads);
    const std::size_t n = 6000 + rng() % 100;  // not a constant: GCC 12 then warns of a loop it cannot run
    std::uniform_real_distribution<double> ux(0, width), uy(0, static_cast<double>(n) / width);
    std::vector<double> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = ux(rng), y[i] = uy(rng);
    VerletList moved;
    moved.set_strip(strip), moved.set_threads(threads);
    moved.build(x.data(), y.data(), n, 1.0, 0, width);
    REQUIRE(moved.pair_count() > n);
    CHECK_FALSE(moved.in_cell_order());
    // The grains drift a little (less than skin / 2), then are renumbered in the cell order.
    std::uniform_real_distribution<double> jitter(-0.3 * VerletList::kSkin / 2, 0.3 * VerletList::kSkin / 2);
    for (std::size_t i = 0; i < n; ++i) x[i] += jitter(rng), y[i] += jitter(rng);
    const std::vector<std::uint32_t> order = moved.cell_order();
    std::vector<double> x2(n), y2(n);
    for (std::size_t k = 0; k < n; ++k) x2[k] = x[order[k]], y2[k] = y[order[k]];
    const long version = moved.version();
    std::vector<double> scratch;
    moved.renumber_in_cell_order(scratch);
    CHECK(moved.in_cell_order());
    CHECK(moved.version() == version + 1);
    CHECK(moved.rebuilds() == 1);
    moved.build(x2.data(), y2.data(), n, 1.0, 0, width);
    CHECK(moved.rebuilds() == 1);  // the renamed list still holds: nothing moved skin / 2
    VerletList fresh;
    fresh.set_strip(strip), fresh.set_threads(threads);
    std::vector<double> rx(moved.reference_x(), moved.reference_x() + n), ry(moved.reference_y(), moved.reference_y() + n);
    fresh.build(rx.data(), ry.data(), n, 1.0, 0, width);
    CHECK(fresh.pairs() == moved.pairs());
    CHECK(fresh.first_pair() == moved.first_pair());
    CHECK(fresh.last_pair() == moved.last_pair());
    CHECK(fresh.cell_order() == moved.cell_order());
    CHECK(fresh.in_cell_order());
  }
}

TEST_SUITE_END();
