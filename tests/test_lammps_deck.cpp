// The LAMMPS decks of silo crosscheck --backends native,lammps: Tsuji's damping form, with its
// input chosen by inversion, is Eq. (4)'s damping for every effective mass; the decks hold the
// native member's filling, the outlet's corners and the lid; what LAMMPS cannot express is
// refused, naming the key. (tests/crosscheck_native_agrees_with_lammps.sh runs them.)
#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "contact/restitution_damping.h"
#include "src/core/number_text.h"
#include "src/core/random.h"
#include "src/sim/filling.h"
#include "src/sim/scenario.h"
#include "src/verify/lammps_deck.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;

namespace {

const char* kSmall = R"({"silo": {"width": 12, "outlet": {"width": 5}}, "grains": {"count": 200},
                         "filling": {"max_settle_time": 1}, "time": {"transient": 0.5, "duration": 2},
                         "ensemble": {"members": 2}})";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("tsuji_damping_with_the_inverted_input_is_eq4_for_any_effective_mass") {
  for (const double e : {0.1, 0.3, 0.5, 0.9, 0.99}) {
    const double c = tsuji_polynomial(tsuji_input_for(e, "contact.restitution"));
    // LAMMPS: gamma_n = P(e') sqrt(m_e k_n), the form of Eq. (4) for every pair. Where P is
    // flat (e -> 1), the doubles next to e' move P by a few 1e-13 of itself; elsewhere 2e-16.
    const double precision = e > 0.95 ? 1e-12 : 1e-15;
    for (const double m_e : {0.2, 0.39, 0.785})
      CHECK(c * std::sqrt(m_e * 1e6) == doctest::Approx(normal_damping(1e6, m_e, e)).epsilon(precision));
  }
}

TEST_CASE("restitutions_tsujis_form_cannot_reach_are_refused_naming_the_key") {
  CHECK_THROWS_WITH_AS(tsuji_input_for(0.01, "contact.restitution"), doctest::Contains("contact.restitution = 0.01"),
                       ScenarioError);
  CHECK_THROWS_AS(check_lammps_scenario(parse_scenario(kSmall, "small", {"walls.restitution=0.9999"})), ScenarioError);
  CHECK_NOTHROW(check_lammps_scenario(parse_scenario(kSmall, "small", {"walls.restitution=1"})));
}

TEST_CASE("what_the_decks_cannot_express_is_refused_naming_the_key") {
  auto refused = [](const std::string& set) {
    try {
      check_lammps_scenario(parse_scenario(kSmall, "small", {set}));
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(contains(refused("effects.reinsertion=false"), "effects.reinsertion"));
  CHECK(contains(refused("filling.lattice_spacing=0.95"), "filling.lattice_spacing"));
  CHECK(contains(refused("time.transient=0.555"), "time.transient"));  // 5550 steps, not whole intervals of 100
  CHECK(contains(refused(R"(silo.obstacles=[{"from": [-2, 3], "to": [2, 3]}])"), "silo.obstacles[0]: a plate"));
  CHECK(refused(R"(silo.obstacles=[{"x": 0, "y": 3, "diameter": 1}])") == "");  // a disc is a cylinder
  CHECK(refused("contact.friction=0") == "");  // and with it the spins off: fix nve
  CHECK(contains(lammps_decks(parse_scenario(kSmall, "small", {"contact.friction=0", "walls.friction=0"}), 0, GrainState{}, 1).flow,
                 "fix move all nve\n"));
}

TEST_CASE("the_decks_hold_the_native_filling_the_outlet_corners_and_the_lid") {
  const Scenario s = parse_scenario(kSmall, "small", {"silo.outlet.center=1"});
  Rng rng(7);
  const GrainState filled = fill_silo(s, silo_geometry(s), rng);
  const LammpsDecks d = lammps_decks(s, 3, filled, 7);
  CHECK(contains(d.data, "200 atoms"));
  char first[128];
  std::snprintf(first, sizeof first, "1 1 %.17g 1 %.17g %.17g 0\n", 2 * filled.radius[0], filled.x[0], filled.y[0]);
  CHECK(contains(d.data, first));
  // Settling: a lid over the whole base; flowing: the base on both sides of the outlet, whose
  // corners are at e -+ D/2 = -1.5 and 3.5.
  CHECK(contains(d.settle, "region lid block -7 7 -0.050000000000000003 0 "));
  CHECK(!contains(d.settle, "base_left"));
  CHECK(contains(d.flow, "region base_left block -7 -1.5 "));
  CHECK(contains(d.flow, "region base_right block 3.5 7 "));
  CHECK(!contains(d.flow, "lid"));
  CHECK(contains(d.flow, "damping tsuji"));
  CHECK(contains(d.settle, "fix settled all halt 1000 v_kinetic_per_grain < 0.001 error continue"));
  CHECK(contains(d.flow, "run 25000"));  // transient 5000 + 20000 sampled steps, one run
  CHECK(contains(d.flow, "fix events all python/invoke 10 end_of_step step"));
  CHECK(events_every(parse_scenario(kSmall, "small", {"time.sample_every=25", "time.transient=0.5"})) == 5);
  // An outlet flush with the right wall (s = 0) has no base to its right.
  const Scenario flush = parse_scenario(kSmall, "small", {"silo.outlet.gap_to_right_wall=0"});
  CHECK(!contains(lammps_decks(flush, 0, filled, 7).flow, "base_right"));
}

TEST_CASE("tsuji_input_for_hertz_gives_the_exact_hertz_damping_factor") {
  for (const double e : {0.3, 0.7, 0.9}) {
    const double input = tsuji_input_for(e, "contact.restitution", NormalModel::hertz);
    CHECK(tsuji_polynomial(input) == doctest::Approx(hertz_damping_factor(e)).epsilon(1e-12));
    // The Hertz factor is not Eq. (4)'s: the two inputs differ.
    CHECK(std::fabs(input - tsuji_input_for(e, "contact.restitution")) > 1e-3);
  }
}

TEST_CASE("the_decks_name_pair_granulars_words_for_each_law_and_refuse_dmt") {
  const LammpsDecks hmr = lammps_decks(parse_scenario(kSmall, "small", {"contact.normal=hertz", "contact.tangential=mindlin",
                                                                         "contact.tangential_stiffness=8e5", "contact.rolling=sds",
                                                                         "contact.rolling_stiffness=1e3", "contact.rolling_damping=0.5",
                                                                         "contact.rolling_friction=0.25"}),
                                       0, GrainState{}, 1);
  const std::string damping = exact_text(tsuji_input_for(0.9, "contact.restitution", NormalModel::hertz));
  const std::string words = "hertz 1000000 " + damping + " tangential mindlin 800000 1 0.40000000000000002 rolling sds 1000 0.5 0.25 damping tsuji";
  CHECK(contains(hmr.flow, "pair_coeff * * " + words + "\n"));
  CHECK(contains(hmr.flow, "wall/gran/region granular " + words + " region base_left"));  // walls inherit the law
  const LammpsDecks spring = lammps_decks(parse_scenario(kSmall, "small", {"contact.tangential=spring", "walls.tangential=dashpot"}), 0,
                                          GrainState{}, 1);
  CHECK(contains(spring.flow, "pair_coeff * * hooke 1000000 0.87556105264220818 tangential linear_history 285714.28571428568 1 "));
  CHECK(contains(spring.flow, "wall/gran/region granular hooke 1000000 0.87556105264220818 tangential linear_nohistory 1 "));
  try {
    check_lammps_scenario(parse_scenario(kSmall, "small", {"walls.normal=dmt", "walls.surface_energy=0.1"}));
    FAIL("dmt was not refused");
  } catch (const ScenarioError& e) {
    CHECK(contains(e.what(), "walls.normal"));
  }
}
