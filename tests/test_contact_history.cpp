// The contact history of the laws with springs (engine/contact_history.h) lasts as long as the
// contact: a loaded stack held by its springs stays put across forced list rebuilds and the
// grains' reordering, on native and on box2d (which realigns it at every step); a silo with the
// tangential spring and rolling resistance takes the same steps, bit for bit, on one thread and
// on two, and resumed from a checkpoint; and the paper's scenes never take this path.
#include <cstring>

#include <doctest/doctest.h>

#include "box2d_backend/box2d_backend.h"
#include "src/core/checkpoint.h"
#include "src/sim/member_run.h"
#include "src/sim/scenario.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");

using namespace silo;
using namespace silo::test;

namespace {

ContactParams spring_law(bool rolling) {
  ContactParams p;
  p.tangential = TangentialModel::spring;
  p.tangential_stiffness = 2.0 / 7.0 * p.stiffness;
  if (rolling) p.rolling = RollingModel::sds, p.rolling_stiffness = 1e4, p.rolling_damping = 1, p.rolling_friction = 0.1;
  return p;
}

// Three discs, no spin (a disc would roll): two on the floor with a gap, one resting on both. Its
// weight loads both pair contacts tangentially; only their springs' memory holds it up. Index 0
// is the top disc, so that reordering the grains row by row renumbers them all.
template <class B>
double stack_sinks(bool force_rebuilds) {
  const ContactParams law = spring_law(false);
  const double r = 0.5, gap = 0.2;
  const double h = std::sqrt((2 * r) * (2 * r) - (r + gap / 2) * (r + gap / 2));
  const std::vector<Disc> discs = {{0, r + h, 0, 0, 0, r}, {-(r + gap / 2), r, 0, 0, 0, r}, {r + gap / 2, r, 0, 0, 0, r}};
  Effects e;
  e.rotation = false;
  B b(grains(discs), BackendConfig{law, law, 1.0, 1e-4, e, {}}, {{{-10, 0}, {10, 0}}}, nullptr);
  b.advance(20000);  // settles into its springs
  const std::size_t top = index_of(b.state(), 0);
  const double start = b.state().y[top];
  for (int k = 0; k < 40; ++k) {
    b.advance(337);
    if (force_rebuilds) b.state_changed();  // the list rebuilt, the history realigned by key
  }
  return start - b.state().y[index_of(b.state(), 0)];
}

}  // namespace

TEST_CASE("a_stack_held_by_its_springs_stays_put_across_rebuilds_reordering_and_backends") {
  for (const bool rebuilds : {false, true}) {
    CAPTURE(rebuilds);
    const double native_sink = stack_sinks<NativeBackend>(rebuilds);
    const double box2d_sink = stack_sinks<Box2DBackend>(rebuilds);
    MESSAGE("top disc sank ", native_sink, " (native), ", box2d_sink, " (box2d) in 13480 steps");
    CHECK(std::fabs(native_sink) < 1e-9);
    CHECK(std::fabs(box2d_sink) < 1e-9);
  }
  // Without the memory the same stack slides apart: the paper's dashpot lets it sink.
  ContactParams dashpot;
  const double r = 0.5, gap = 0.2, h = std::sqrt(1 - (r + gap / 2) * (r + gap / 2));
  Effects e;
  e.rotation = false;
  NativeBackend b(grains({{0, r + h, 0, 0, 0, r}, {-(r + gap / 2), r, 0, 0, 0, r}, {r + gap / 2, r, 0, 0, 0, r}}),
                  BackendConfig{dashpot, dashpot, 1.0, 1e-4, e, {}}, {{{-10, 0}, {10, 0}}}, nullptr);
  b.advance(20000);
  const double start = b.state().y[index_of(b.state(), 0)];
  b.advance(13480);
  CHECK(start - b.state().y[index_of(b.state(), 0)] > 1e-4);
}

namespace {

Scenario spring_silo() {
  return parse_scenario("{}", "history.json",
                        {"silo.width=20", "silo.outlet.width=6", "grains.count=1200", "reinsertion.below=1", "contact.stiffness=1e5",
                         "time.dt=3e-4", "contact.tangential=spring", "contact.rolling=sds", "contact.rolling_stiffness=2e3",
                         "contact.rolling_damping=0.5", "contact.rolling_friction=0.1"});
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void check_same(const GrainState& a, const GrainState& b) {
  CHECK(same_bits(a.x, b.x));
  CHECK(same_bits(a.y, b.y));
  CHECK(same_bits(a.vx, b.vx));
  CHECK(same_bits(a.vy, b.vy));
  CHECK(same_bits(a.omega, b.omega));
  CHECK(a.id == b.id);
}

constexpr long kSettle = 3000, kFlow = 3000;

GrainState run(const Scenario& s, const std::string& backend, int threads) {
  SiloSetup silo = make_silo(s, backend, 5);
  silo.backend->set_threads(threads);
  silo.backend->advance(kSettle);
  silo.backend->set_walls(silo.geometry.walls(false));
  silo.backend->advance(kFlow);
  REQUIRE(silo.events->discharged > 0);
  return silo.backend->state();
}

}  // namespace

TEST_CASE("a_silo_with_springs_takes_the_same_steps_on_one_thread_and_two_and_resumed") {
  const Scenario s = spring_silo();
  REQUIRE(s.effects.contact_history());
  for (const std::string backend : {"native", "box2d"}) {
    CAPTURE(backend);
    const GrainState one = run(s, backend, 1);
    check_same(one, run(s, backend, 2));
    // Saved mid-discharge (not at a reordering), resumed in a new silo.
    const std::string path = scratch_path("history_" + backend + ".ckpt");
    {
      SiloSetup silo = make_silo(s, backend, 5);
      silo.backend->advance(kSettle);
      silo.backend->set_walls(silo.geometry.walls(false));
      silo.backend->advance(kFlow / 2 + 37);
      CheckpointWriter w;
      silo.backend->save(w);
      silo.events->save(w);
      w.write_file(path, "history");
    }
    SiloSetup silo = make_silo(s, backend, 5);
    silo.backend->set_walls(silo.geometry.walls(false));
    CheckpointReader r(path, "history");
    silo.backend->load(r);
    silo.events->load(r);
    silo.backend->set_threads(2);
    silo.backend->advance(kFlow / 2 - 37);
    check_same(one, silo.backend->state());
  }
}

TEST_CASE("the_papers_scenes_keep_no_contact_history") {
  const Scenario s = parse_scenario("{}", "paper.json", {});
  CHECK(s.contact.paper_law());
  CHECK(s.walls.paper_law());
  CHECK_FALSE(s.effects.contact_history());
  CHECK_FALSE(s.effects.hertz);
  // And a scene that names a law beyond it says so in its effects.
  const Scenario h = parse_scenario("{}", "hertz.json", {"contact.normal=hertz", "contact.tangential=mindlin", "contact.youngs_modulus=1e7"});
  CHECK(h.effects.hertz);
  CHECK(h.effects.tangential_spring);
  CHECK(h.contact.tangential_stiffness == doctest::Approx(8 * (1e7 / 2.6) / (2 * 1.7)));
  CHECK(h.contact.stiffness == doctest::Approx(4.0 / 3.0 * 1e7 / (2 * (1 - 0.09))));
  // The walls inherit the grains' material, k_n derived from E included; given their own k_n, no E.
  CHECK(h.walls.stiffness == h.contact.stiffness);
  CHECK(h.walls.tangential_stiffness == h.contact.tangential_stiffness);
  const Scenario w = parse_scenario("{}", "walls.json", {"contact.normal=hertz", "contact.youngs_modulus=1e7", "walls.stiffness=5e5"});
  CHECK(w.walls.stiffness == 5e5);
  CHECK(w.resolved["walls"]["youngs_modulus"].is_null());
}

TEST_CASE("walls_with_a_simpler_law_drop_the_grains_parameters_they_have_no_use_for") {
  // Inherited, not refused: the user wrote none of these for the walls.
  const Scenario s = parse_scenario("{}", "mixed.json",
                                    {"contact.normal=hertz", "contact.youngs_modulus=1e7", "contact.tangential=mindlin", "contact.rolling=sds",
                                     "contact.rolling_stiffness=1e3", "contact.rolling_friction=0.1", "walls.normal=linear",
                                     "walls.stiffness=1e6", "walls.tangential=dashpot", "walls.rolling=none"});
  CHECK(s.walls.paper_law());
  CHECK(s.walls.rolling_friction == 0);
  CHECK(s.resolved["walls"]["tangential_stiffness"].is_null());
  CHECK(s.resolved["walls"]["youngs_modulus"].is_null());
  CHECK(s.contact.rolling_friction == 0.1);
  // Written for the walls, they are still refused, naming the key.
  CHECK_THROWS_WITH_AS(parse_scenario("{}", "w.json", {"contact.tangential=spring", "walls.tangential=dashpot", "walls.tangential_stiffness=5"}),
                       doctest::Contains("walls.tangential_stiffness"), ScenarioError);
  CHECK_THROWS_WITH_AS(parse_scenario("{}", "w.json", {"walls.rolling_friction=0.1"}), doctest::Contains("walls.rolling_friction"), ScenarioError);
}

TEST_SUITE_END();
