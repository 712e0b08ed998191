// grains.species and contact.pairs: several kinds of grain in one scene, each with its fraction,
// size distribution, density and material; two species meet by the mixing rules of
// contact/mixing_rules.h unless contact.pairs gives their contact.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "src/core/grain_state.h"

#include "src/sim/scenario_schema.h"

namespace silo::scenario_detail {

const std::vector<std::string>& species_material_fields() {
  static const std::vector<std::string> fields = {"stiffness", "youngs_modulus", "poisson_ratio", "restitution",
                                                  "friction", "tangential_damping_ratio", "tangential_stiffness",
                                                  "surface_energy", "rolling_stiffness", "rolling_damping", "rolling_friction"};
  return fields;
}

namespace {

SizeDistribution size_distribution_of(const std::string& shape, const std::string& origin, const std::string& key) {
  if (shape == "uniform_diameter") return SizeDistribution::UniformDiameter;
  if (shape == "uniform_area") return SizeDistribution::UniformArea;
  if (shape == "gaussian") return SizeDistribution::Gaussian;
  throw ScenarioError(origin + ": key '" + key + "' must be uniform_diameter, uniform_area or gaussian, got '" + shape + "'");
}

const char* size_distribution_name(SizeDistribution d) {
  switch (d) {
    case SizeDistribution::UniformArea: return "uniform_area";
    case SizeDistribution::Gaussian: return "gaussian";
    case SizeDistribution::UniformDiameter: break;
  }
  return "uniform_diameter";
}

// The material fields of `e` (a species' or a pair's) laid over `base`, each checked.
// `youngs`, `nu`: the modulus behind base's k_n (0: none); updated where e gives them.
void overlay_material(const json& e, const std::string& at, ContactParams& p, double& youngs, double& nu, bool kt_derived,
                      bool& kt_from_modulus, const std::string& origin) {
  auto given = [&](const char* f) { return e.contains(f); };
  auto field = [&](const char* f) { return at + "." + f; };
  const bool curved = p.normal != NormalModel::linear;
  if (given("youngs_modulus") || given("poisson_ratio")) {
    require(curved, origin, field(given("youngs_modulus") ? "youngs_modulus" : "poisson_ratio"),
            "applies to the hertz and dmt laws; the linear law takes a stiffness");
    require(!given("stiffness"), origin, field("stiffness"), "is given with a Young's modulus, which sets it; give one of the two");
    if (given("youngs_modulus")) youngs = e["youngs_modulus"].get<double>();
    if (given("poisson_ratio")) nu = e["poisson_ratio"].get<double>();
    require(youngs > 0, origin, field("youngs_modulus"), youngs == 0 ? "is needed with poisson_ratio" : "must be > 0, got " + num(youngs));
    require(nu > -1 && nu < 0.5, origin, field("poisson_ratio"), "must be in (-1, 0.5), got " + num(nu));
    p.stiffness = 4.0 / 3.0 * youngs / (2 * (1 - nu * nu));
  }
  if (given("stiffness")) p.stiffness = e["stiffness"].get<double>(), youngs = 0;
  for (auto [name, f] : {std::pair{"restitution", &ContactParams::restitution}, std::pair{"friction", &ContactParams::friction},
                         std::pair{"tangential_damping_ratio", &ContactParams::tangential_damping_ratio}})
    if (given(name)) p.*f = e[name].get<double>();
  validate_contact(p, at, origin);

  if (given("surface_energy")) {
    require(p.normal == NormalModel::dmt, origin, field("surface_energy"), "applies to the dmt law only");
    p.surface_energy = e["surface_energy"].get<double>();
    require(p.surface_energy >= 0, origin, field("surface_energy"), "must be >= 0, got " + num(p.surface_energy));
  }
  if (given("tangential_stiffness")) {
    require(p.tangential != TangentialModel::dashpot, origin, field("tangential_stiffness"),
            "applies to the spring and mindlin laws; the dashpot has no spring");
    p.tangential_stiffness = e["tangential_stiffness"].get<double>();
    require(p.tangential_stiffness > 0, origin, field("tangential_stiffness"), "must be > 0, got " + num(p.tangential_stiffness));
    kt_from_modulus = false;
  } else if (kt_derived) {
    // The scene's default k_t, for this material: 2/7 k_n (spring, linear), 8 G_eff (mindlin, from E).
    if (p.tangential == TangentialModel::spring && !curved) p.tangential_stiffness = 2.0 / 7.0 * p.stiffness;
    if (p.tangential == TangentialModel::mindlin && youngs > 0)
      p.tangential_stiffness = 8 * (youngs / (2 * (1 + nu))) / (2 * (2 - nu)), kt_from_modulus = true;
  }
  for (auto [name, f] : {std::pair{"rolling_stiffness", &ContactParams::rolling_stiffness},
                         std::pair{"rolling_damping", &ContactParams::rolling_damping},
                         std::pair{"rolling_friction", &ContactParams::rolling_friction}})
    if (given(name)) {
      require(p.rolling == RollingModel::sds, origin, field(name), "applies to rolling sds (contact.rolling is none)");
      p.*f = e[name].get<double>();
      require(p.*f >= 0, origin, field(name), "must be >= 0, got " + num(p.*f));
    }
  if (p.rolling == RollingModel::sds)
    require(p.rolling_stiffness > 0, origin, field("rolling_stiffness"), "must be > 0 with rolling sds, got 0");
}

json material_json(const ContactParams& p) {
  json j = {{"stiffness", p.stiffness}, {"restitution", p.restitution}, {"friction", p.friction},
            {"tangential_damping_ratio", p.tangential_damping_ratio}};
  if (p.normal == NormalModel::dmt) j["surface_energy"] = p.surface_energy;
  if (p.tangential != TangentialModel::dashpot) j["tangential_stiffness"] = p.tangential_stiffness;
  if (p.rolling == RollingModel::sds)
    j["rolling_stiffness"] = p.rolling_stiffness, j["rolling_damping"] = p.rolling_damping, j["rolling_friction"] = p.rolling_friction;
  return j;
}

}  // namespace

void parse_species_sizes(const json& user, const json& r, Scenario& s, const std::string& origin) {
  s.species.clear();
  const json& list = r.at(pointer_of("grains.species"));
  if (list.is_null()) {
    Scenario::Species one;
    one.name = "grains", one.fraction = 1;
    one.diameter = s.grains.diameter, one.polydispersity = s.grains.polydispersity, one.density = s.grains.density;
    one.size_distribution = s.grains.size_distribution;
    s.species.push_back(one);
    return;
  }
  require(!s.scene.given, origin, "grains.species", "applies to a filled silo; an explicit scene places its grains itself");
  require(list.size() <= 255, origin, "grains.species", "has " + std::to_string(list.size()) + " entries; at most 255");
  double total = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const json& e = list[k];
    const std::string at = "grains.species[" + std::to_string(k) + "]";
    Scenario::Species sp;
    sp.name = e["name"].get<std::string>();
    require(!sp.name.empty(), origin, at + ".name", "must not be empty");
    for (const auto& other : s.species)
      require(other.name != sp.name, origin, at + ".name", "'" + sp.name + "' names two species");
    sp.fraction = e["fraction"].get<double>();
    require(sp.fraction > 0 && sp.fraction <= 1, origin, at + ".fraction", "must be in (0, 1], got " + num(sp.fraction));
    total += sp.fraction;
    sp.diameter = e.value("diameter", s.grains.diameter);
    require(sp.diameter > 0, origin, at + ".diameter", "must be > 0, got " + num(sp.diameter));
    sp.polydispersity = e.value("polydispersity", s.grains.polydispersity);
    require(sp.polydispersity >= 0 && sp.polydispersity < 1, origin, at + ".polydispersity", "must be in [0, 1), got " + num(sp.polydispersity));
    sp.density = e.value("density", s.grains.density);
    require(sp.density > 0, origin, at + ".density", "must be > 0, got " + num(sp.density));
    sp.size_distribution = e.contains("size_distribution")
                               ? size_distribution_of(e["size_distribution"].get<std::string>(), origin, at + ".size_distribution")
                               : s.grains.size_distribution;
    s.species.push_back(sp);
  }
  require(std::fabs(total - 1) <= 1e-9, origin, "grains.species", "fractions add up to " + num(total) + ", not 1");
  (void)user;
}

void parse_species_materials(const json& user, json& r, Scenario& s, const std::string& origin, Solver solver) {
  const std::size_t ns = s.species.size();
  // Counts: the largest remainders of fraction x N, ties to the earlier species; ids in ranges.
  std::vector<double> remainder(ns);
  int assigned = 0;
  for (std::size_t a = 0; a < ns; ++a) {
    const double share = s.species[a].fraction * s.grains.count;
    s.species[a].count = static_cast<int>(std::floor(share));
    remainder[a] = share - s.species[a].count, assigned += s.species[a].count;
  }
  for (; assigned < s.grains.count; ++assigned) {
    const auto a = static_cast<std::size_t>(std::max_element(remainder.begin(), remainder.end()) - remainder.begin());
    ++s.species[a].count, remainder[a] = -1;
  }
  std::uint32_t first = 0;
  for (auto& sp : s.species) sp.first_id = first, first += static_cast<std::uint32_t>(sp.count);

  auto user_gave = [&](const std::string& path) { return user.contains(pointer_of(path)) && !user.at(pointer_of(path)).is_null(); };
  const json& contact_youngs = r.at(pointer_of("contact.youngs_modulus"));
  const double base_youngs = contact_youngs.is_null() ? 0 : contact_youngs.get<double>();
  const double base_nu = r.at(pointer_of("contact.poisson_ratio")).get<double>();
  const bool kt_derived = !user_gave("contact.tangential_stiffness");
  const json& list = r.at(pointer_of("grains.species"));
  for (std::size_t a = 0; a < ns; ++a) {
    auto& sp = s.species[a];
    SpeciesMaterial& m = sp.material;
    m.contact = s.contact, m.youngs_modulus = base_youngs, m.poisson_ratio = base_nu;
    m.tangential_from_modulus = kt_derived && s.contact.tangential == TangentialModel::mindlin && base_youngs > 0;
    if (!list.is_null()) {
      require(solver != Solver::Rigid, origin, "grains.species",
              "box2d_rigid runs Box2D's own solver with one kind of grain; use --backend native or box2d");
      overlay_material(list[a], "grains.species[" + std::to_string(a) + "]", m.contact, m.youngs_modulus, m.poisson_ratio,
                       kt_derived, m.tangential_from_modulus, origin);
    }
    // The walls meet each species with the walls' own values where walls.* gives them, and the
    // species' values where they inherit.
    sp.walls = s.walls;
    if (!list.is_null()) {
      const ContactParams& c = m.contact;
      auto inherit = [&](const char* name, double ContactParams::*f) {
        if (!user_gave(std::string("walls.") + name)) sp.walls.*f = c.*f;
      };
      if (!user_gave("walls.stiffness") && !user_gave("walls.youngs_modulus")) sp.walls.stiffness = c.stiffness;
      inherit("restitution", &ContactParams::restitution);
      inherit("friction", &ContactParams::friction);
      inherit("tangential_damping_ratio", &ContactParams::tangential_damping_ratio);
      if (sp.walls.normal == NormalModel::dmt) inherit("surface_energy", &ContactParams::surface_energy);
      if (sp.walls.tangential != TangentialModel::dashpot && c.tangential != TangentialModel::dashpot)
        inherit("tangential_stiffness", &ContactParams::tangential_stiffness);
      if (sp.walls.rolling == RollingModel::sds && c.rolling == RollingModel::sds) {
        inherit("rolling_stiffness", &ContactParams::rolling_stiffness);
        inherit("rolling_damping", &ContactParams::rolling_damping);
        inherit("rolling_friction", &ContactParams::rolling_friction);
      }
    }
  }
  s.pair_contact.assign(ns * ns, ContactParams{});
  for (std::size_t a = 0; a < ns; ++a)
    for (std::size_t b = 0; b < ns; ++b)
      s.pair_contact[a * ns + b] = a == b ? s.species[a].material.contact : mixed_contact(s.species[a].material, s.species[b].material);

  const json& pairs = r.at(pointer_of("contact.pairs"));
  if (pairs.is_null()) return;
  require(!list.is_null(), origin, "contact.pairs", "needs grains.species: the contact of two species");
  std::vector<bool> seen(ns * ns, false);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const json& e = pairs[k];
    const std::string at = "contact.pairs[" + std::to_string(k) + "]";
    std::size_t ab[2];
    for (int side = 0; side < 2; ++side) {
      const std::string name = e["species"][side].get<std::string>();
      const auto it = std::find_if(s.species.begin(), s.species.end(), [&](const auto& sp) { return sp.name == name; });
      require(it != s.species.end(), origin, at + ".species", "names '" + name + "', which is not in grains.species");
      ab[side] = static_cast<std::size_t>(it - s.species.begin());
    }
    require(!e.contains("youngs_modulus") && !e.contains("poisson_ratio"), origin,
            at + (e.contains("youngs_modulus") ? ".youngs_modulus" : ".poisson_ratio"),
            "does not apply to a pair: give its stiffness (a pair's modulus is the species' E_eff)");
    require(!seen[ab[0] * ns + ab[1]], origin, at + ".species", "gives a pair given before");
    seen[ab[0] * ns + ab[1]] = seen[ab[1] * ns + ab[0]] = true;
    ContactParams p = s.pair_contact[ab[0] * ns + ab[1]];
    double youngs = 0, nu = 0.3;
    bool from_modulus = false;
    overlay_material(e, at, p, youngs, nu, false, from_modulus, origin);
    s.pair_contact[ab[0] * ns + ab[1]] = s.pair_contact[ab[1] * ns + ab[0]] = p;
  }
}

void write_species(json& r, const Scenario& s) {
  if (!s.several_species()) return;
  const std::size_t ns = s.species.size();
  json list = json::array(), pairs = json::array();
  for (std::size_t a = 0; a < ns; ++a) {
    const auto& sp = s.species[a];
    json e = material_json(s.pair_contact[a * ns + a]);
    e["name"] = sp.name, e["fraction"] = sp.fraction, e["count"] = sp.count, e["first_id"] = sp.first_id;
    e["diameter"] = sp.diameter, e["polydispersity"] = sp.polydispersity, e["density"] = sp.density;
    e["size_distribution"] = size_distribution_name(sp.size_distribution);
    if (sp.material.youngs_modulus > 0) e["youngs_modulus"] = sp.material.youngs_modulus, e["poisson_ratio"] = sp.material.poisson_ratio;
    e["walls"] = material_json(sp.walls);
    list.push_back(e);
    for (std::size_t b = a + 1; b < ns; ++b) {
      json p = material_json(s.pair_contact[a * ns + b]);
      p["species"] = {sp.name, s.species[b].name};
      pairs.push_back(p);
    }
  }
  r["grains"]["species"] = list;
  r["contact"]["pairs"] = pairs;
}

}  // namespace silo::scenario_detail

namespace silo {

bool Scenario::species_materials_differ() const {
  auto same = [](const ContactParams& a, const ContactParams& b) {
    return a.stiffness == b.stiffness && a.restitution == b.restitution && a.friction == b.friction &&
           a.tangential_damping_ratio == b.tangential_damping_ratio && a.surface_energy == b.surface_energy &&
           a.tangential_stiffness == b.tangential_stiffness && a.rolling_stiffness == b.rolling_stiffness &&
           a.rolling_damping == b.rolling_damping && a.rolling_friction == b.rolling_friction;
  };
  for (const auto& p : pair_contact)
    if (!same(p, contact)) return true;
  for (const auto& sp : species)
    if (!same(sp.walls, walls)) return true;
  return false;
}

double Scenario::largest_diameter() const {
  double d = 0;
  for (const auto& sp : species) d = std::max(d, sp.largest_diameter());
  return species.empty() ? grains.diameter * (1 + grains.polydispersity) : d;
}

double Scenario::smallest_diameter() const {
  double d = 1e300;
  for (const auto& sp : species) d = std::min(d, sp.smallest_diameter());
  return species.empty() ? grains.diameter * (1 - grains.polydispersity) : d;
}

double Scenario::heaviest_grain_mass() const {
  double m = 0;
  for (const auto& sp : species) m = std::max(m, disc_mass(sp.density, sp.largest_diameter() / 2));
  return m;
}

double Scenario::lightest_grain_mass() const {
  double m = 1e300;
  for (const auto& sp : species) m = std::min(m, disc_mass(sp.density, sp.smallest_diameter() / 2));
  return m;
}

double Scenario::mean_disc_area() const {
  if (species.size() <= 1)
    return std::numbers::pi / 4 * grains.diameter * grains.diameter * mean_squared_diameter_ratio(grains.size_distribution, grains.polydispersity);
  double area = 0;
  for (const auto& sp : species)
    area += sp.fraction * std::numbers::pi / 4 * sp.diameter * sp.diameter * mean_squared_diameter_ratio(sp.size_distribution, sp.polydispersity);
  return area;
}

}  // namespace silo
