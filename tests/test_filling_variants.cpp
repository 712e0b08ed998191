// What the paper leaves unstated, as scenario keys: the shape of the size distribution, a rough
// base of fixed discs, a poured filling. Each at its default changes no fingerprint.
#include <algorithm>
#include <cmath>

#include <doctest/doctest.h>

#include "src/sim/member_run.h"
#include "src/sim/scenario.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;
using namespace silo::test;

namespace {

std::string error_of(const std::string& json) {
  try {
    parse_scenario(json, "test.json");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("new_keys_at_their_defaults_leave_the_fingerprint_as_before_they_existed") {
  const Scenario plain = parse_scenario("{}", "paper.json");
  const nlohmann::json f = fingerprint_form(plain.resolved);
  CHECK_FALSE(f["grains"].contains("size_distribution"));
  CHECK_FALSE(f["silo"].contains("base"));  // the section too, once empty
  CHECK_FALSE(f["filling"].contains("method"));
  CHECK(plain.resolved["grains"]["size_distribution"] == "uniform_diameter");  // results still say what ran
  // Written out at its default, a key is the same scenario; at another value it is another one.
  const Scenario stated = parse_scenario(
      R"({"grains": {"size_distribution": "uniform_diameter"}, "silo": {"base": {"grain_diameter": 0}}, "filling": {"method": "lattice"}})",
      "paper.json");
  CHECK(member_fingerprint(stated, "native", 0) == member_fingerprint(plain, "native", 0));
  for (const char* variant : {R"({"grains": {"size_distribution": "uniform_area"}})", R"({"silo": {"base": {"grain_diameter": 1}}})",
                              R"({"filling": {"method": "poured"}})"}) {
    const Scenario v = parse_scenario(variant, "paper.json");
    CHECK(member_fingerprint(v, "native", 0) != member_fingerprint(plain, "native", 0));
    CHECK(settled_fingerprint(v, "native", 0) != settled_fingerprint(plain, "native", 0));
  }
}

TEST_CASE("bad_variant_values_are_refused_naming_the_key") {
  CHECK(contains(error_of(R"({"grains": {"size_distribution": "lognormal"}})"), "'grains.size_distribution'"));
  CHECK(contains(error_of(R"({"filling": {"method": "rained"}})"), "'filling.method'"));
  CHECK(contains(error_of(R"({"silo": {"base": {"grain_diameter": -1}}})"), "'silo.base.grain_diameter'"));
  CHECK(contains(error_of(R"({"silo": {"base": {"grain_diameter": 16}, "outlet": {"width": 10}}})"), "(W - D)/2 = 15"));
}

TEST_CASE("each_size_distribution_has_its_moments_within_d_1_plus_minus_p") {
  // 40000 draws: the mean of (D/d)^2 against its exact value within 4 standard errors, and the
  // distribution's own signature: D^2 uniform (half below the mid value of D^2), or the
  // truncated normal's variance (p/2)^2 <z^2>.
  const double p = 0.1;
  const int n = 40000;
  for (const auto shape : {SizeDistribution::UniformDiameter, SizeDistribution::UniformArea, SizeDistribution::Gaussian}) {
    Rng rng(7);
    double sum = 0, sum2 = 0, sq = 0, sq2 = 0, lo = 2, hi = 0;
    int below_mid_area = 0;
    for (int k = 0; k < n; ++k) {
      const double x = draw_diameter_ratio(shape, p, rng);
      lo = std::min(lo, x), hi = std::max(hi, x);
      sum += x, sum2 += x * x, sq += x * x, sq2 += x * x * x * x;
      below_mid_area += x * x < 1 + p * p;
    }
    CAPTURE(static_cast<int>(shape));
    CHECK(lo >= 1 - p);
    CHECK(hi <= 1 + p);
    const double m2 = sq / n, m2_err = std::sqrt((sq2 / n - m2 * m2) / n);
    CHECK(std::fabs(m2 - mean_squared_diameter_ratio(shape, p)) < 4 * m2_err);
    const double var = sum2 / n - (sum / n) * (sum / n);
    if (shape == SizeDistribution::UniformDiameter) CHECK(var == doctest::Approx(p * p / 3).epsilon(0.03));
    if (shape == SizeDistribution::Gaussian) CHECK(var == doctest::Approx(p * p / 4 * truncated_normal_variance()).epsilon(0.03));
    if (shape == SizeDistribution::UniformArea) CHECK(std::fabs(below_mid_area - n / 2) < 4 * std::sqrt(n / 4.0));
  }
  CHECK(truncated_normal_variance() == doctest::Approx(0.77374).epsilon(1e-4));
}

TEST_CASE("the_default_filling_draws_the_diameters_it_always_drew") {
  // The uniform-diameter draw, written out: the shipped members were filled with exactly these.
  const Scenario s = parse_scenario(R"({"grains": {"count": 50}})", "paper.json");
  Rng rng(5), again(5);
  const GrainState st = fill_silo(s, silo_geometry(s), rng);
  for (std::size_t k = 0; k < st.size(); ++k) {
    again.uniform(), again.uniform();  // the jitter's angle and distance
    CHECK(st.radius[k] == s.grains.diameter * (1 + s.grains.polydispersity * again.uniform(-1, 1)) / 2);
    again.uniform(), again.uniform();  // the velocities
  }
}

TEST_CASE("a_poured_filling_overlaps_nothing_and_lies_in_its_column") {
  const Scenario s = parse_scenario(R"({"grains": {"count": 3000}, "filling": {"method": "poured"}})", "paper.json");
  const SiloGeometry g = silo_geometry(s);
  Rng rng(11);
  const GrainState st = fill_silo(s, g, rng);
  REQUIRE(st.size() == 3000);
  const double top = initial_fill_top(s);
  double area = 0, highest = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    CHECK(st.x[i] - st.radius[i] >= -g.width / 2);
    CHECK(st.x[i] + st.radius[i] <= g.width / 2);
    CHECK(st.y[i] - st.radius[i] >= 0);
    CHECK(st.y[i] + st.radius[i] <= top);
    area += std::numbers::pi * st.radius[i] * st.radius[i], highest = std::max(highest, st.y[i]);
    for (std::size_t j = i + 1; j < st.size(); ++j) {
      const double dx = st.x[j] - st.x[i], dy = st.y[j] - st.y[i], reach = st.radius[i] + st.radius[j];
      if (dx * dx + dy * dy < reach * reach) FAIL("grains " << i << " and " << j << " overlap");
    }
  }
  // The column is filled to its stated solid fraction, and evenly (its top layer is occupied).
  CHECK(area / (g.width * top) == doctest::Approx(kPouredSolidFraction).epsilon(0.05));
  CHECK(highest > top - 2);
  // The lattice's top lies below: the poured grains fall further.
  CHECK(top > initial_fill_top(parse_scenario(R"({"grains": {"count": 3000}})", "paper.json")));
}

TEST_CASE("a_rough_base_is_one_row_of_touching_fixed_discs_for_every_outlet_and_the_outlet_cuts_it") {
  // The closed silo's discs do not depend on the outlet (a sweep settles it once for all of
  // them); the open outlet removes those reaching into it. W = 40, d_b = 1.5: 26 discs from the left wall.
  auto discs = [](const char* outlet, bool closed) {
    const Scenario s = parse_scenario(std::string(R"({"silo": {"base": {"grain_diameter": 1.5}, "outlet": )") + outlet + "}}", "paper.json");
    const SiloGeometry g = silo_geometry(s);
    std::vector<double> xs;
    for (const auto& w : g.walls(closed))
      if (w.radius > 0) {
        CHECK(w.a.x == w.b.x);
        CHECK(w.a.y == 0);
        CHECK(w.radius == 0.75);
        if (!closed) CHECK((w.a.x + 0.75 <= g.outlet_left + 1e-9 || w.a.x - 0.75 >= g.outlet_right - 1e-9));
        xs.push_back(w.a.x);
      }
    return xs;
  };
  const auto centric = discs(R"({"width": 10, "center": 0})", true), at_wall = discs(R"({"width": 10, "gap_to_right_wall": 0})", true);
  REQUIRE(centric.size() == 26);
  CHECK(centric == at_wall);  // the closed silo is the same for both outlets
  CHECK(centric.front() == doctest::Approx(-19.25));
  for (std::size_t k = 1; k < centric.size(); ++k) CHECK(centric[k] - centric[k - 1] == doctest::Approx(1.5));
  // Open: the 7 discs reaching into [-5, 5] are cut out; at s = 0 the 6 reaching into [10, 20].
  CHECK(discs(R"({"width": 10, "center": 0})", false).size() == 26 - 7);
  CHECK(discs(R"({"width": 10, "gap_to_right_wall": 0})", false).size() == 26 - 6);
}

TEST_CASE("a_disc_rebounds_from_a_fixed_disc_with_the_restitution_and_rests_in_the_valley_of_two") {
  ContactParams law;
  law.friction = 0;  // a head-on impact and a symmetric valley need no friction
  {
    // Head on, the fixed disc is a wall: infinite mass, m_e = m, and Eq. (4) gives back e_n exactly
    // up to the integrator's O(dt) in the contact time (about 1e-3 of a contact here).
    auto b = native({{0, 1.2, 0, -1, 0, 0.5}}, law, 0, 1e-5, {WallSegment{{0, 0}, {0, 0}, 0.5}});
    b->advance(40000);
    CHECK(b->state().vy[0] == doctest::Approx(0.9).epsilon(2e-3));
    CHECK(b->state().vx[0] == 0);
  }
  {
    // Two fixed discs of radius R touching at x = 0: a disc of radius r settles at the height h
    // where its contacts, at distance L = R + r - delta, carry m g / (2 cos theta) each:
    // h = sqrt(L^2 - R^2), cos theta = h / L, delta = m g / (2 k cos theta).
    const double R = 0.5, r = 0.45, g = 1;
    auto b = native({{0, 1.1, 0, 0, 0, r}}, law, g, 1e-4, {WallSegment{{-R, 0}, {-R, 0}, R}, WallSegment{{R, 0}, {R, 0}, R}});
    b->advance(400000);
    const double m = disc_mass(1, r);
    double h = std::sqrt((R + r) * (R + r) - R * R);
    for (int it = 0; it < 20; ++it) {
      const double L0 = std::hypot(R, h), delta = m * g / (2 * law.stiffness * (h / L0));
      h = std::sqrt((R + r - delta) * (R + r - delta) - R * R);
    }
    CHECK(std::fabs(b->state().y[0] - h) < 1e-7);
    CHECK(std::fabs(b->state().x[0]) < 1e-9);
    CHECK(std::fabs(b->state().vy[0]) < 1e-6);
  }
}

TEST_CASE("a_silo_with_a_rough_base_and_a_poured_filling_settles_and_drains") {
  // A small silo with every variant at once: the grains settle on the fixed discs (none sinks
  // into one) and flow through the outlet.
  const Scenario s = parse_scenario(
      R"({"silo": {"width": 16, "outlet": {"width": 5}, "base": {"grain_diameter": 1}}, "grains": {"count": 400, "size_distribution": "gaussian"},
          "filling": {"method": "poured", "max_settle_time": 15}, "time": {"transient": 2, "duration": 3}, "ensemble": {"members": 1},
          "sampling": {"field_top": 0}})",
      "rough.json");
  MemberRun run(s, "native", 0);
  REQUIRE(run.run(RunControl{}));  // the stability monitor throws on an overlap too deep for the law
  CHECK(run.result().lost == 0);
  CHECK(run.result().total().discharged > 5);  // it drains: a jam would stop the count at a few grains
  // No grain ends inside a fixed disc: every centre keeps its distance but for a small overlap.
  const GrainState& st = run.backend().state();
  double closest = INFINITY;
  for (const auto& w : silo_geometry(s).walls(false))
    if (w.radius > 0)
      for (std::size_t i = 0; i < st.size(); ++i)
        closest = std::min(closest, std::hypot(st.x[i] - w.a.x, st.y[i] - w.a.y) - st.radius[i] - w.radius);
  CHECK(closest > -0.01);
  CHECK(closest < 0.1);  // and some grain does rest on one
}
