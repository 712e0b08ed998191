// The clogging protocol (clogging.*, src/sim/clogging.h): the arch finder on constructed arches
// (the lowest bridge is found, grains beside it are not in it, a chain that reaches one side only
// is no arch; over an obstacle, the chains from each corner to it); the pulse moves nothing outside its region; a flowing outlet is no clog; a narrow
// outlet clogs, each clog is recorded with an arch and broken, and a member stopped and resumed
// mid-avalanche records the same avalanches, bit for bit.
#include <cmath>

#include <doctest/doctest.h>

#include "src/sim/member_run.h"
#include "src/sim/scenario.h"
#include "tests/helpers.h"

using namespace silo;
using namespace silo::test;

namespace {

SiloGeometry outlet_of_width(double D) {
  SiloGeometry g;
  g.width = 20, g.outlet_left = -D / 2, g.outlet_right = D / 2;
  return g;
}

// A grain contact as the engine records it: the normal from `a` towards `b`.
ContactRecord touching(const GrainState& st, std::size_t a, std::size_t b) {
  const double dx = st.x[b] - st.x[a], dy = st.y[b] - st.y[a], l = std::hypot(dx, dy);
  return {st.id[a], static_cast<long>(st.id[b]), -1, 1e-4, 1, 0, dx / l, dy / l};
}
ContactRecord on_wall(const GrainState& st, std::size_t a, double nx, double ny) {
  return {st.id[a], -1, 0, 1e-4, 1, 0, nx, ny};
}

}  // namespace

TEST_SUITE_BEGIN("fast");

TEST_CASE("the_arch_finder_finds_the_lowest_bridge_over_the_outlet_and_nothing_else") {
  // Four grains bridge an outlet of width 3: the ends lean on the corners (down and outwards),
  // a grain above the middle touches two of them, and a fifth beside the outlet rests on the base.
  const double r = 0.5;
  GrainState st = grains({{-1.6, 0.35, 0, 0, 0, r}, {-0.6, 0.75, 0, 0, 0, r}, {0.4, 0.75, 0, 0, 0, r},
                          {1.4, 0.35, 0, 0, 0, r}, {-0.1, 1.6, 0, 0, 0, r}, {-4, 0.5, 0, 0, 0, r}});
  const SiloGeometry g = outlet_of_width(3);
  std::vector<ContactRecord> c = {touching(st, 0, 1), touching(st, 1, 2), touching(st, 2, 3), touching(st, 4, 1),
                                  touching(st, 4, 2), on_wall(st, 0, 0.2, -0.98), on_wall(st, 3, -0.1, -0.99),
                                  on_wall(st, 5, 0, -1)};
  const Arch a = find_arch(st, c, g, 6);
  REQUIRE(a.found());
  CHECK(a.grains == std::vector<std::uint32_t>{0, 1, 2, 3});
  REQUIRE(a.xyr.size() == 12);  // x, y, r of each, in the chain's order
  CHECK(a.xyr[0] == -1.6);
  CHECK(a.xyr[10] == 0.35);
  CHECK(a.span == doctest::Approx((1.4 - 0.1 * r) - (-1.6 + 0.2 * r)));
  CHECK(a.apex == doctest::Approx(0.75));
  // Without the middle contact, the way round over grain 4 is the bridge.
  c.erase(c.begin() + 1);
  const Arch round = find_arch(st, c, g, 6);
  CHECK(round.grains == std::vector<std::uint32_t>{0, 1, 4, 2, 3});
  CHECK(round.apex == doctest::Approx(1.6));
  // ... unless the chain may not rise that high.
  CHECK_FALSE(find_arch(st, c, g, 1.5).found());
  // A chain that reaches the left side only is no arch.
  c.erase(c.begin() + 5);  // grain 3's wall contact
  CHECK_FALSE(find_arch(st, c, g, 6).found());
}

TEST_CASE("over_an_obstacle_the_arch_is_the_two_chains_from_the_base_to_it") {
  // An obstacle over an outlet of width 3: one grain on each corner, each leaning on a grain that
  // leans on the obstacle; nothing bridges the outlet beneath it.
  const double r = 0.5;
  GrainState st = grains({{-1.8, 0.45, 0, 0, 0, r}, {-0.95, 0.95, 0, 0, 0, r}, {0.95, 0.95, 0, 0, 0, r}, {1.8, 0.45, 0, 0, 0, r}});
  SiloGeometry g = outlet_of_width(3);
  g.obstacles.push_back({{0, 1.7}, {0, 1.7}, 0.6});
  const long obstacle = static_cast<long>(g.walls(false).size()) - 1;
  auto on_obstacle = [&](std::size_t a) {
    ContactRecord c = on_wall(st, a, -st.x[a] / std::hypot(st.x[a], 1.7 - st.y[a]), (1.7 - st.y[a]) / std::hypot(st.x[a], 1.7 - st.y[a]));
    c.wall = obstacle;
    return c;
  };
  std::vector<ContactRecord> c = {touching(st, 0, 1), touching(st, 2, 3), on_obstacle(1), on_obstacle(2),
                                  on_wall(st, 0, 0.3, -0.95), on_wall(st, 3, -0.3, -0.95)};
  const Arch a = find_arch(st, c, g, 6);
  REQUIRE(a.found());
  CHECK(a.grains == std::vector<std::uint32_t>{0, 1, 2, 3});
  CHECK(a.span == doctest::Approx((1.8 - 0.3 * r) - (-1.8 + 0.3 * r)));
  CHECK(a.apex == doctest::Approx(0.95));
  // One side open: the grains flow past the obstacle there, no clog's arch.
  c.erase(c.begin() + 3);
  CHECK_FALSE(find_arch(st, c, g, 6).found());
}

TEST_CASE("grains_at_rest_are_a_clog_even_with_nothing_just_over_the_outlet") {
  const double r = 0.5;
  const SiloGeometry g = outlet_of_width(3);
  // Grains resting beside the outlet and up on an obstacle: none within D of the outlet below D.
  GrainState st = grains({{-4.2, 0.5, 0, 0, 0, r}, {-3.6, 3.5, 0.01, 0, 0, r}, {3.6, 3.5, 0, -0.01, 0, r}, {4.2, 0.5, 0, 0, 0, r}});
  CHECK(at_rest_near_outlet(st, g, 0.05));
  st.vy[1] = -0.2;  // one of them still falling: not yet
  CHECK_FALSE(at_rest_near_outlet(st, g, 0.05));
  // A grain over the outlet decides alone: a fast one far away does not matter.
  GrainState over = grains({{0.2, 1.0, 0, 0.01, 0, r}, {-8, 10, 0, -1, 0, r}});
  CHECK(at_rest_near_outlet(over, g, 0.05));
  over.vx[0] = 0.1;
  CHECK_FALSE(at_rest_near_outlet(over, g, 0.05));
  // An empty silo (every grain gone below the base) is no clog.
  CHECK_FALSE(at_rest_near_outlet(grains({{0, -2, 0, 0, 0, r}}), g, 0.05));
}

TEST_CASE("the_pulse_moves_no_grain_outside_its_region") {
  const double r = 0.5;
  GrainState st = grains({{0, 0.6, 0, 0, 0, r}, {1.9, 0.6, 0, 0, 0, r}, {3.2, 0.6, 0, 0, 0, r}, {0, 3.5, 0, 0, 0, r},
                          {0, -0.7, 0, -1, 0, r}, {-2.4, 2, 0.1, 0, 0, r}});
  const GrainState before = st;
  const SiloGeometry g = outlet_of_width(3);
  CHECK(apply_pulse(st, g, 3, 2) == 3);  // the middle, one leaning on a corner (within d beyond it), one up at x = -2.4
  for (std::size_t i = 0; i < st.size(); ++i) {
    CAPTURE(i);
    const bool inside = in_pulse_region(g, 3, before.x[i], before.y[i], r);
    CHECK(st.vy[i] == before.vy[i] + (inside ? 2 : 0));
    CHECK(st.vx[i] == before.vx[i]);
    CHECK(st.x[i] == before.x[i]);
    CHECK(st.y[i] == before.y[i]);
  }
  CHECK_FALSE(in_pulse_region(g, 3, 3.2, 0.6, r));  // beyond a diameter from the corner
  CHECK_FALSE(in_pulse_region(g, 3, 0, 3.5, r));    // above the region
  CHECK_FALSE(in_pulse_region(g, 3, 0, -0.7, r));   // already out
}

TEST_CASE("the_clogging_keys_are_checked_naming_the_key") {
  auto refused = [](const std::string& set) {
    try {
      parse_scenario(R"({"clogging": {"avalanches": 5}})", "c.json", {set});
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(refused("effects.reinsertion=false").find("'clogging.avalanches' needs an open outlet and reinsertion") != std::string::npos);
  CHECK(refused("clogging.detect_time=0").find("'clogging.detect_time' must be > 0") != std::string::npos);
  CHECK(refused("clogging.pulse.height=-1").find("'clogging.pulse.height' must be > 0") != std::string::npos);
  CHECK(refused("clogging.avalanches=-1").find("'clogging.avalanches' must be in [0, 1e6]") != std::string::npos);
  CHECK(refused("clogging.pulse.speed=3").empty());
  // Off by default, and then the fingerprint is today's.
  const Scenario off = parse_scenario("{}", "c.json", {}), zero = parse_scenario("{}", "c.json", {"clogging.avalanches=0"});
  CHECK_FALSE(off.clogging.on());
  CHECK(member_fingerprint(off, "native", 0) == member_fingerprint(zero, "native", 0));
}

TEST_CASE("a_flowing_outlet_is_no_clog") {
  const Scenario s = parse_scenario(R"({"silo": {"width": 16, "outlet": {"width": 8}}, "grains": {"count": 400},
    "filling": {"max_settle_time": 3}, "clogging": {"avalanches": 3, "max_time": 4}, "ensemble": {"members": 1}})",
                                    "flow.json", {});
  MemberRun run(s, "native", 0);
  REQUIRE(run.run(RunControl{}));
  const MemberResult& m = run.result();
  CHECK(m.avalanches.empty());
  CHECK(m.avalanche_censored > 40);  // one avalanche all along, cut by max_time
  CHECK_FALSE(m.jammed);
}

TEST_SUITE_END();

TEST_SUITE_BEGIN("slow");

namespace {

const char* kNarrow = R"({"silo": {"width": 10, "outlet": {"width": 3}}, "grains": {"count": 250},
  "contact": {"tangential": "spring"}, "filling": {"max_settle_time": 4},
  "clogging": {"avalanches": 4, "max_time": 60}, "ensemble": {"members": 1}})";

}  // namespace

TEST_CASE("a_narrow_outlet_clogs_and_each_clog_is_recorded_with_its_arch_and_broken") {
  const Scenario s = parse_scenario(kNarrow, "narrow.json", {});
  MemberRun run(s, "native", 0);
  REQUIRE(run.run(RunControl{}));
  const MemberResult& m = run.result();
  MESSAGE("avalanches: ", m.avalanches.size(), ", cut: ", m.avalanche_censored);
  REQUIRE(m.avalanches.size() >= 2);
  double previous_end = -1;
  for (std::size_t k = 0; k < m.avalanches.size(); ++k) {
    const Avalanche& a = m.avalanches[k];
    CAPTURE(k);
    CHECK(a.grains > 0);
    if (k == 0) CHECK(a.pulses == 0);  // the opening started it
    else CHECK(a.pulses >= 1);
    CHECK(a.start >= previous_end);
    previous_end = a.start + a.duration;
    // The clog's arch: a bridge wider than the outlet, of more grains than the outlet is wide.
    REQUIRE(a.arch.found());
    CHECK(a.arch.span >= 3 - 1e-9);
    CHECK(a.arch.grains.size() >= 3);
    CHECK(a.arch.apex > 0);
  }
  CHECK(m.lost == 0);
  // The picture of the last clog: its arch's grains are among those near the outlet.
  REQUIRE_FALSE(m.last_clog_grains.empty());
  const std::vector<double>& arch = m.avalanches.back().arch.xyr;
  REQUIRE(arch.size() == 3 * m.avalanches.back().arch.grains.size());
  for (std::size_t k = 0; k < arch.size(); k += 3) {
    bool pictured = false;
    for (std::size_t j = 0; j + 2 < m.last_clog_grains.size(); j += 3)
      pictured = pictured || (m.last_clog_grains[j] == arch[k] && m.last_clog_grains[j + 1] == arch[k + 1]);
    CHECK(pictured);
  }
}

TEST_CASE("a_clogging_member_stopped_mid_avalanche_resumes_bit_for_bit") {
  const Scenario s = parse_scenario(kNarrow, "narrow.json", {"clogging.avalanches=3"});
  MemberRun whole(s, "native", 0);
  REQUIRE(whole.run(RunControl{}));
  // Stopped at a chunk in the protocol's phase, checkpointed, resumed by a new run.
  const std::string ckpt = scratch_path("clog.ckpt");
  std::atomic<bool> stop{false};
  MemberRun first(s, "native", 0);
  RunControl c;
  c.checkpoint_path = ckpt;
  c.stop = &stop;
  c.checkpoint_minutes = 0;
  c.checkpoint_steps = 1000;
  // One chunk a call, until the first avalanche is recorded: the second is then under way.
  for (int k = 0; first.phase() != MemberRun::Phase::Done; ++k) {
    stop = true;
    REQUIRE_FALSE(first.run(c));
    if (first.result().avalanches.size() == 1 && first.phase() == MemberRun::Phase::Avalanches) break;
  }
  REQUIRE(first.phase() == MemberRun::Phase::Avalanches);
  // What silo sweep --plan reports of it, read from the file alone.
  const MemberResult saved = checkpointed_result(s, "native", 0, ckpt);
  CHECK(saved.avalanches.size() == 1);
  CHECK(saved.transient_steps + saved.sampling_steps == first.result().transient_steps + first.result().sampling_steps);
  CHECK_THROWS_AS(checkpointed_result(s, "native", 1, ckpt), std::runtime_error);  // another member's file
  MemberRun resumed(s, "native", 0);
  resumed.load_checkpoint(ckpt);
  REQUIRE(resumed.run(RunControl{}));
  const MemberResult &a = whole.result(), &b = resumed.result();
  REQUIRE(a.avalanches.size() == b.avalanches.size());
  for (std::size_t k = 0; k < a.avalanches.size(); ++k) {
    CAPTURE(k);
    CHECK(a.avalanches[k].grains == b.avalanches[k].grains);
    CHECK(a.avalanches[k].start == b.avalanches[k].start);
    CHECK(a.avalanches[k].duration == b.avalanches[k].duration);
    CHECK(a.avalanches[k].arch.grains == b.avalanches[k].arch.grains);
    CHECK(a.avalanches[k].arch.span == b.avalanches[k].arch.span);
  }
  const GrainState &sa = whole.backend().state(), &sb = resumed.backend().state();
  REQUIRE(sa.size() == sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) CHECK(sa.x[i] == sb.x[i]);
}

TEST_SUITE_END();
