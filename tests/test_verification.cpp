// The classic particle-level verification experiments (scenarios/verification/), run as explicit
// scenes through the same backend as the silo and measured from their trajectory files, against
// the analytic answers of this contact law (src/verify/impact_theory.h).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <doctest/doctest.h>

#include "src/sim/explicit_scene.h"
#include "src/verify/impact_theory.h"
#include "src/verify/verification.h"
#include "contact/vec2.h"
#include "tests/helpers.h"
#include <array>

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

namespace {

Scenario verification(const std::string& name, const std::vector<std::string>& sets = {}) {
  return load_scenario(std::string(SILO_SOURCE_DIR) + "/scenarios/verification/" + name + ".json", sets);
}

// A trajectory file as rows of named columns.
std::vector<std::map<std::string, double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream h(line); std::getline(h, line, ',');) names.push_back(line);
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, double> row;
    std::stringstream f(line);
    for (const auto& n : names) {
      std::string cell;
      std::getline(f, cell, ',');
      row[n] = std::stod(cell);
    }
    rows.push_back(row);
  }
  return rows;
}

struct Recorded {
  std::vector<std::map<std::string, double>> grains, contacts;
  SceneResult result;
};

Recorded run_recorded(const Scenario& s, const std::string& tag) {
  const std::string path = test::scratch_path("verification_" + tag + ".csv");
  Recorded r;
  r.result = run_explicit_scene(s, "native", {path, 1});
  r.grains = read_csv(path);
  r.contacts = read_csv(path + ".contacts");
  std::filesystem::remove(path);
  std::filesystem::remove(path + ".contacts");
  return r;
}

}  // namespace

TEST_CASE("normal_impact_on_a_wall_restitutes_e_and_lasts_pi_over_the_damped_frequency") {
  for (double e : {0.3, 0.5, 0.7, 0.9, 1.0}) {
    CAPTURE(e);
    const Scenario s = verification("normal_impact_wall", {"contact.restitution=" + std::to_string(e)});
    const double m = disc_mass(1, 0.5);
    const NormalImpact theory = normal_impact(s.walls, m, 1.0);
    const Recorded r = run_recorded(s, "normal_wall");
    // Measured from the files: rebound speed, contact rows x dt, deepest overlap.
    const double rebound = r.grains.back().at("vy");
    const double contact_time = static_cast<double>(r.contacts.size()) * s.time.dt;
    double peak = 0;
    for (const auto& c : r.contacts) peak = std::max(peak, c.at("overlap"));
    MESSAGE("e " << e << ": rebound " << rebound << ", contact " << contact_time << " (theory " << theory.contact_time
                 << "), peak overlap " << peak << " (theory " << theory.peak_overlap << ")");
    CHECK(theory.restitution == doctest::Approx(e).epsilon(1e-9));  // Eq. 4, by quadrature
    CHECK(rebound == doctest::Approx(e).epsilon(2e-3));
    CHECK(std::fabs(contact_time - theory.contact_time) <= 1.01 * s.time.dt);  // within one step
    CHECK(peak == doctest::Approx(theory.peak_overlap).epsilon(1e-3));
    // Energy balance: all of it is kinetic before and after; a fraction e^2 is left.
    CHECK(r.result.energy_final == doctest::Approx(e * e * r.result.energy_initial).epsilon(4e-3));
  }
}

TEST_CASE("unequal_discs_collide_with_the_effective_mass_and_conserve_momentum") {
  for (double e : {0.5, 0.9}) {
    CAPTURE(e);
    const Scenario s = verification("normal_impact_pair", {"contact.restitution=" + std::to_string(e)});
    const double m1 = disc_mass(1, 0.5), m2 = disc_mass(1, 0.3), m_e = m1 * m2 / (m1 + m2);
    const NormalImpact theory = normal_impact(s.contact, m_e, 1.0);
    const Recorded r = run_recorded(s, "pair");
    std::map<double, std::map<double, double>> vx;  // id -> time -> vx
    for (const auto& g : r.grains) vx[g.at("id")][g.at("time")] = g.at("vx");
    const double t_end = r.grains.back().at("time");
    const double v1 = vx[1][t_end], v2 = vx[2][t_end];
    const double contact_time = static_cast<double>(r.contacts.size()) * s.time.dt;
    CHECK((v2 - v1) / 1.0 == doctest::Approx(e).epsilon(2e-3));
    CHECK(std::fabs(contact_time - theory.contact_time) <= 1.01 * s.time.dt);
    CHECK(m1 * v1 + m2 * v2 == doctest::Approx(m1 * 0.5 - m2 * 0.5).epsilon(1e-12));  // momentum, to round-off
    // Energy: the centre-of-mass part stays, the relative part is multiplied by e^2.
    const double p = m1 * 0.5 - m2 * 0.5, e_cm = p * p / (2 * (m1 + m2)), e_rel = 0.5 * m_e * 1.0;
    CHECK(kinetic_energy(r.result.final_state) == doctest::Approx(e_cm + e * e * e_rel).epsilon(4e-3));
  }
}

TEST_CASE("oblique_impact_matches_theory_from_0_to_90_degrees_in_both_regimes") {
  const Scenario s = verification("oblique_impact_wall");
  std::vector<double> angles;
  for (double a = 0; a <= 85; a += 5) angles.push_back(a);
  angles.push_back(89);
  const auto points = oblique_impact_sweep(s, "native", angles);
  int sliding = 0, dashpot = 0;
  for (const auto& p : points) {
    CAPTURE(p.angle_deg);
    CHECK(p.vt_dem == doctest::Approx(p.vt_theory).epsilon(1e-4).scale(1));  // |diff| < 1e-4 v_n (+ relative)
    CHECK(std::fabs(p.spin_dem - p.spin_theory) < 1e-3);
    CHECK(p.vn_dem == doctest::Approx(p.vn_theory).epsilon(1e-4));
    if (p.angle_deg > 0) (p.sliding ? sliding : dashpot) += 1;
  }
  CHECK(points.front().vt_dem == 0.0);  // head on: no tangential force, no spin
  CHECK(points.front().spin_dem == 0.0);
  CHECK(sliding >= 2);  // both regimes are crossed
  CHECK(dashpot >= 10);
  // Sliding throughout: tangential impulse = mu x integral |F_n| (the paper's F_n pulls a little
  // at the end, so that is 0.2% above mu x the normal impulse m v_n (1 + e)).
  const double m = disc_mass(1, 0.5);
  const NormalImpact normal = normal_impact(s.walls, m, 1.0 / std::sqrt(2.0));
  const double spin_sliding = -2 * s.walls.friction * normal.absolute_normal_impulse / (m * (1.0 / std::sqrt(2.0)));
  CHECK(points.back().spin_theory == doctest::Approx(spin_sliding).epsilon(1e-6));
  CHECK(points.back().spin_dem == doctest::Approx(spin_sliding).epsilon(1e-3));
  CHECK(normal.absolute_normal_impulse > normal.normal_impulse);
}

TEST_CASE("spinning_unequal_discs_conserve_momentum_and_balance_energy") {
  const Scenario s = verification("pair_with_spin");
  const SceneResult r = run_explicit_scene(s, "native", {});
  const GrainState before = scene_grains(s), &after = r.final_state;
  auto momentum = [](const GrainState& g) {
    double px = 0, py = 0, l = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
      px += g.mass[i] * g.vx[i], py += g.mass[i] * g.vy[i];
      l += g.mass[i] * (g.x[i] * g.vy[i] - g.y[i] * g.vx[i]) + 0.5 * g.mass[i] * g.radius[i] * g.radius[i] * g.omega[i];
    }
    return std::array<double, 3>{px, py, l};
  };
  // Energy: (1 - e^2) of the normal relative motion and the slip energy of the reference.
  const std::size_t i = before.id[0] == 1 ? 0 : 1, j = 1 - i;
  const Vec2 d{before.x[j] - before.x[i], before.y[j] - before.y[i]};
  const Vec2 n = (1 / std::sqrt(dot(d, d))) * d, t = perp(1, n);
  const Vec2 dv{before.vx[i] - before.vx[j], before.vy[i] - before.vy[j]};
  const double v_n = dot(dv, n), u0 = dot(dv, t) + before.radius[i] * before.omega[i] + before.radius[j] * before.omega[j];
  const double m_e = before.mass[i] * before.mass[j] / (before.mass[i] + before.mass[j]);
  const TangentialImpact tan = tangential_impact(s.contact, m_e, v_n, u0, m_e / 3);
  const double e = s.contact.restitution;
  const double loss_theory = 0.5 * m_e * v_n * v_n * (1 - e * e) + 0.5 * (m_e / 3) * (u0 * u0 - tan.slip_after * tan.slip_after);
  const double loss_dem = kinetic_energy(before) - kinetic_energy(after);
  // Linear momentum to round-off. Angular momentum (about the origin, spins included) only to
  // O(overlap): the law puts the torque arms at the full radii R_i, R_j (paper Sec. II, as
  // LAMMPS' granular styles do), which sum to more than the distance between the centres by the
  // overlap delta, so dL/dt = delta (n x F_t) and |Delta L| <= delta_max |J_t|.
  const auto p0 = momentum(before), p1 = momentum(after);
  CHECK(p1[0] == doctest::Approx(p0[0]).epsilon(1e-12).scale(1));
  CHECK(p1[1] == doctest::Approx(p0[1]).epsilon(1e-12).scale(1));
  const double peak = normal_impact(s.contact, m_e, v_n).peak_overlap;
  MESSAGE("angular momentum change " << p1[2] - p0[2] << ", bound delta_max |J_t| = " << peak * std::fabs(tan.tangential_impulse));
  CHECK(std::fabs(p1[2] - p0[2]) <= peak * std::fabs(tan.tangential_impulse));
  MESSAGE("energy lost: DEM " << loss_dem << ", theory " << loss_theory << " (slip " << u0 << " -> " << tan.slip_after << ")");
  CHECK(loss_dem == doctest::Approx(loss_theory).epsilon(1e-2));
}

TEST_CASE("a_sliding_disc_rolls_at_two_thirds_of_its_speed") {
  const Scenario s = verification("sliding_to_rolling");
  const SceneResult r = run_explicit_scene(s, "native", {});
  const GrainState& g = r.final_state;
  CHECK(g.vx[0] == doctest::Approx(2.0 / 3.0).epsilon(1e-3));
  CHECK(std::fabs(g.vx[0] + g.radius[0] * g.omega[0]) < 1e-3);  // rolling: no slip
}

TEST_SUITE_END();
