// Grain species (grains.species, contact.pairs): the mixing rules reduce to a species' own
// contact and follow LAMMPS' pair granular otherwise; a mixture fills the silo with each
// species' exact count, sizes and masses, well mixed; each pair of grains meets with its pair's
// law (a head-on impact rebounds with the mixed restitution), each species meets the walls with
// its own; a mixture silo takes the same steps on one thread and two; bad species are refused
// naming the field.
#include <cmath>
#include <cstring>

#include <doctest/doctest.h>

#include "box2d_backend/box2d_backend.h"
#include "src/sim/filling.h"
#include "src/sim/member_run.h"
#include "src/sim/scenario.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;
using namespace silo::test;

namespace {

const char* kMixture = R"({"silo": {"width": 20, "outlet": {"width": 6}}, "reinsertion": {"below": 1},
  "grains": {"count": 1001, "species": [
    {"name": "glass", "fraction": 0.7, "restitution": 0.9},
    {"name": "rubber", "fraction": 0.3, "diameter": 1.5, "density": 0.5, "restitution": 0.5, "friction": 0.8}]},
  "contact": {"stiffness": 1e5}, "time": {"dt": 3e-4}})";

std::string refused(const std::string& text, const std::vector<std::string>& sets = {}, Solver solver = Solver::SoftContact) {
  try {
    parse_scenario(text, "mix.json", sets, solver);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("mixing_rules_reduce_to_a_species_own_contact_and_mix_as_pair_granular") {
  SpeciesMaterial a, b;
  a.contact.restitution = 0.9, b.contact.restitution = 0.4;
  a.contact.friction = 0.2, b.contact.friction = 0.8;
  a.contact.stiffness = 1e6, b.contact.stiffness = 4e6;
  const ContactParams same = mixed_contact(a, a);
  CHECK(same.stiffness == a.contact.stiffness);
  CHECK(same.restitution == a.contact.restitution);
  const ContactParams ab = mixed_contact(a, b);
  CHECK(ab.stiffness == doctest::Approx(2e6).epsilon(1e-15));
  CHECK(ab.restitution == doctest::Approx(0.6).epsilon(1e-15));
  CHECK(ab.friction == doctest::Approx(0.4).epsilon(1e-15));
  // From Young's moduli: k_n = 4/3 E_eff, 1/E_eff = (1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b; and
  // mindlin's 8 G_eff. Of one material they are the single-species values.
  a.youngs_modulus = 1e7, a.poisson_ratio = 0.3, b.youngs_modulus = 3e7, b.poisson_ratio = 0.2;
  a.tangential_from_modulus = b.tangential_from_modulus = true;
  const ContactParams e = mixed_contact(a, b);
  CHECK(e.stiffness == doctest::Approx(4.0 / 3.0 / (0.91 / 1e7 + 0.96 / 3e7)).epsilon(1e-14));
  const double g_a = 1e7 / 2.6, g_b = 3e7 / 2.4;
  CHECK(e.tangential_stiffness == doctest::Approx(8 / (1.7 / g_a + 1.8 / g_b)).epsilon(1e-14));
  const ContactParams aa = mixed_contact(a, SpeciesMaterial(a));
  CHECK(aa.stiffness == doctest::Approx(4.0 / 3.0 * 1e7 / (2 * 0.91)).epsilon(1e-14));
  CHECK(aa.tangential_stiffness == doctest::Approx(8 * g_a / (2 * 1.7)).epsilon(1e-14));
}

TEST_CASE("a_mixture_scenario_resolves_counts_ranges_pairs_and_walls") {
  const Scenario s = parse_scenario(kMixture, "mix.json", {});
  REQUIRE(s.species.size() == 2);
  // 700.7 and 300.3 grains: the larger remainder takes the last one.
  CHECK(s.species[0].count == 701);
  CHECK(s.species[1].count == 300);
  CHECK(s.species[1].first_id == 701);
  CHECK(s.effects.species);
  CHECK(s.effects.polydispersity);
  CHECK(s.pair_contact[0].restitution == 0.9);
  CHECK(s.pair_contact[3].restitution == 0.5);
  CHECK(s.pair_contact[1].restitution == doctest::Approx(std::sqrt(0.45)).epsilon(1e-15));
  CHECK(s.pair_contact[2].friction == doctest::Approx(std::sqrt(0.32)).epsilon(1e-15));
  // Each species meets the walls with its own values where walls.* gives none.
  CHECK(s.species[1].walls.restitution == 0.5);
  CHECK(s.species[1].walls.friction == 0.8);
  const Scenario w = parse_scenario(kMixture, "mix.json", {"walls.friction=0.1"});
  CHECK(w.species[1].walls.friction == 0.1);
  CHECK(w.species[1].walls.restitution == 0.5);
  // What ran is written: every species, resolved, and every pair.
  const auto& written = s.resolved["grains"]["species"];
  CHECK(written[1]["count"] == 300);
  CHECK(written[1]["diameter"] == 1.5);
  CHECK(s.resolved["contact"]["pairs"][0]["species"] == nlohmann::json({"glass", "rubber"}));
  // An explicit pair replaces the mixing rule.
  const Scenario p = parse_scenario(kMixture, "mix.json", {R"(contact.pairs=[{"species": ["rubber", "glass"], "friction": 0.05}])"});
  CHECK(p.pair_contact[1].friction == 0.05);
  CHECK(p.pair_contact[2].friction == 0.05);
  CHECK(p.pair_contact[1].restitution == doctest::Approx(std::sqrt(0.45)).epsilon(1e-15));
  // Species of one material and another size: no lookup, the paper's path.
  const Scenario sizes = parse_scenario(R"({"grains": {"count": 100, "species": [{"name": "a", "fraction": 0.5},
                                          {"name": "b", "fraction": 0.5, "diameter": 2}]}})", "sizes.json", {});
  CHECK_FALSE(sizes.effects.species);
  CHECK(sizes.effects.polydispersity);
  CHECK(sizes.contact.paper_law());
}

TEST_CASE("a_mixture_fills_with_each_species_count_size_and_mass_well_mixed") {
  const Scenario s = parse_scenario(kMixture, "mix.json", {});
  Rng rng(3);
  const GrainState g = fill_silo(s, silo_geometry(s), rng);
  REQUIRE(g.size() == 1001);
  std::vector<int> seen(1001, 0);
  int rubber = 0, rubber_low = 0;
  for (std::size_t k = 0; k < g.size(); ++k) {
    ++seen.at(g.id[k]);
    const auto& sp = s.species[g.id[k] >= s.species[1].first_id ? 1 : 0];
    CHECK(2 * g.radius[k] >= sp.smallest_diameter());
    CHECK(2 * g.radius[k] <= sp.largest_diameter());
    CHECK(g.mass[k] == disc_mass(sp.density, g.radius[k]));
    if (&sp == &s.species[1]) ++rubber, rubber_low += k < 500;
  }
  CHECK(std::count(seen.begin(), seen.end(), 1) == 1001);  // ids 0 .. 1000, once each
  CHECK(rubber == 300);
  // Shuffled over the sites: the lower half holds about half the rubber.
  MESSAGE("rubber grains among the 500 lowest: ", rubber_low, " of 300");
  CHECK(rubber_low > 110);
  CHECK(rubber_low < 190);
}

namespace {

// A head-on impact of grains with ids (0, other) at speed v, no gravity, no walls, with two
// species: ids [0, 2) glass, [2, ...) rubber. The rebound over the approach speed.
double pair_restitution(std::uint32_t other, const Scenario& s) {
  const double r = 0.5, v = 0.5;
  GrainState g = grains({{-r - 1e-4, 0, v / 2, 0, 0, r}, {r + 1e-4, 0, -v / 2, 0, 0, r}});
  g.id[1] = other;
  BackendConfig cfg{s.contact, s.walls, 0, 1e-6, s.effects, {}};
  cfg.species = {{0, 2}, s.pair_contact, {s.species[0].walls, s.species[1].walls}};
  NativeBackend b(g, cfg, {}, nullptr);
  b.advance(20000);
  return std::fabs(b.state().vx[1] - b.state().vx[0]) / v;
}

}  // namespace

TEST_CASE("each_pair_of_grains_meets_with_its_pairs_law") {
  const Scenario s = parse_scenario(kMixture, "mix.json", {"contact.stiffness=1e6", "time.dt=1e-4", "contact.friction=0",
                                                            R"(grains.species=[{"name": "glass", "fraction": 0.5, "restitution": 0.9},
                                                               {"name": "rubber", "fraction": 0.5, "restitution": 0.5}])"});
  // Eq. (4)'s restitution, to the integration's accuracy at 2000 steps a contact.
  CHECK(pair_restitution(1, s) == doctest::Approx(0.9).epsilon(2e-3));                // glass on glass
  CHECK(pair_restitution(2, s) == doctest::Approx(std::sqrt(0.45)).epsilon(2e-3));    // glass on rubber
}

TEST_CASE("a_mixture_silo_takes_the_same_steps_on_one_thread_and_two") {
  const Scenario s = parse_scenario(kMixture, "mix.json", {"contact.tangential=spring"});
  for (const std::string backend : {"native", "box2d"}) {
    CAPTURE(backend);
    auto run = [&](int threads) {
      SiloSetup silo = make_silo(s, backend, 5);
      silo.backend->set_threads(threads);
      silo.backend->advance(2000);
      silo.backend->set_walls(silo.geometry.walls(false));
      silo.backend->advance(2000);
      return silo.backend->state();
    };
    const GrainState one = run(1), two = run(2);
    CHECK(std::memcmp(one.x.data(), two.x.data(), one.x.size() * sizeof(double)) == 0);
    CHECK(std::memcmp(one.vy.data(), two.vy.data(), one.vy.size() * sizeof(double)) == 0);
    CHECK(one.id == two.id);
  }
}

TEST_CASE("bad_species_are_refused_naming_the_field") {
  CHECK(contains(refused(kMixture, {R"(grains.species=[{"name": "a", "fraction": 0.5}, {"name": "b", "fraction": 0.4}])"}),
                 "fractions add up to 0.9"));
  CHECK(contains(refused(kMixture, {R"(grains.species=[{"name": "a", "fraction": 1, "densty": 2}])"}),
                 "unknown field 'densty' in 'grains.species[0]' (did you mean 'density'?)"));
  CHECK(contains(refused(kMixture, {R"(grains.species=[{"name": "a", "fraction": 0.5}, {"name": "a", "fraction": 0.5}])"}),
                 "grains.species[1].name"));
  CHECK(contains(refused(kMixture, {R"(grains.species=[{"fraction": 1}])"}), "'grains.species[0]' needs 'name'"));
  CHECK(contains(refused(kMixture, {R"(contact.pairs=[{"species": ["glass", "steel"], "friction": 0.1}])"}),
                 "names 'steel', which is not in grains.species"));
  CHECK(contains(refused(kMixture, {R"(contact.pairs=[{"species": ["glass", "rubber"], "youngs_modulus": 1e7}])"}),
                 "contact.pairs[0].youngs_modulus"));
  CHECK(contains(refused(kMixture, {R"(grains.species=[{"name": "a", "fraction": 1, "restitution": 1.5}])"}),
                 "grains.species[0].restitution"));
  CHECK(contains(refused(kMixture, {R"(grains.species=[{"name": "a", "fraction": 1, "tangential_stiffness": 5}])"}),
                 "grains.species[0].tangential_stiffness"));
  CHECK(contains(refused(kMixture, {"effects.polydispersity=false"}), "species differ in diameter or density"));
  CHECK(contains(refused(R"({"contact": {"pairs": [{"species": ["a", "b"]}]}})"), "contact.pairs"));
  CHECK(contains(refused(kMixture, {}, Solver::Rigid), "grains.species"));
}

TEST_SUITE_END();
