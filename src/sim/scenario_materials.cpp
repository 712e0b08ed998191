// The contact sub-models beyond the paper's law (contact/contact_params.h): the keys
// contact.normal ... contact.rolling_friction, and the walls' (each by default the contact's
// resolved value), read, checked against each other and written back resolved.
#include <cmath>
#include <string>

#include "src/sim/scenario_schema.h"

namespace silo::scenario_detail {
namespace {

template <class Model>
Model model_of(const std::string& text, std::initializer_list<Model> models, const std::string& origin, const std::string& key) {
  std::string choices;
  for (Model m : models) {
    if (text == name_of(m)) return m;
    choices += (choices.empty() ? "" : ", ") + std::string(name_of(m));
  }
  throw ScenarioError(origin + ": key '" + key + "' must be one of " + choices + ", got '" + text + "'");
}

}  // namespace

void validate_contact(const ContactParams& p, const std::string& section, const std::string& origin) {
  require(p.stiffness > 0, origin, section + ".stiffness", "must be > 0, got " + num(p.stiffness));
  require(p.restitution > 0 && p.restitution <= 1, origin, section + ".restitution",
          "must be in (0, 1], got " + num(p.restitution));
  require(p.friction >= 0, origin, section + ".friction", "must be >= 0, got " + num(p.friction));
  require(p.tangential_damping_ratio >= 0, origin, section + ".tangential_damping_ratio",
          "must be >= 0, got " + num(p.tangential_damping_ratio));
}

void parse_material(const json& user, json& r, const std::string& section, ContactParams& p, const std::string& origin,
                    Solver solver) {
  auto user_gave = [&](const std::string& path) { return user.contains(pointer_of(path)) && !user.at(pointer_of(path)).is_null(); };
  const bool walls = section == "walls";
  // A walls key left out takes the contact's resolved value.
  auto value = [&](const std::string& name) -> json {
    const json& v = r.at(pointer_of(section + "." + name));
    return v.is_null() && walls ? r.at(pointer_of("contact." + name)) : v;
  };
  auto key = [&](const std::string& name) { return section + "." + name; };
  // An inherited value the walls' own sub-model has no use for is dropped, not refused: walls
  // with the dashpot under springy grains do not inherit a tangential spring.
  auto given_here = [&](const std::string& name) { return !walls || user_gave("walls." + name); };
  p.normal = model_of(value("normal").get<std::string>(), {NormalModel::linear, NormalModel::hertz, NormalModel::dmt}, origin,
                      key("normal"));
  p.tangential = model_of(value("tangential").get<std::string>(),
                          {TangentialModel::dashpot, TangentialModel::spring, TangentialModel::mindlin}, origin, key("tangential"));
  p.rolling = model_of(value("rolling").get<std::string>(), {RollingModel::none, RollingModel::sds}, origin, key("rolling"));
  if (solver == Solver::Rigid && !p.paper_law())
    throw ScenarioError(origin + ": key '" + key(p.normal != NormalModel::linear ? "normal" : p.tangential != TangentialModel::dashpot ? "tangential" : "rolling") +
                        "': box2d_rigid runs Box2D's own solver, which knows only the paper's law; use --backend native or box2d");
  const bool curved = p.normal != NormalModel::linear;

  // hertz/material: k_n = 4/3 E_eff, E_eff = E / (2 (1 - nu^2)) for two grains of one material.
  json youngs = value("youngs_modulus");
  // Walls given their own k_n have no modulus behind it; walls that inherit the grains' E inherit
  // the k_n it gave, unless they have their own nu.
  if (walls && user_gave("walls.stiffness") && !user_gave("walls.youngs_modulus")) youngs = nullptr;
  const double nu = value("poisson_ratio").get<double>();
  require(nu > -1 && nu < 0.5, origin, key("poisson_ratio"), "must be in (-1, 0.5), got " + num(nu));
  const bool own_youngs = !youngs.is_null() && (!walls || user_gave("walls.youngs_modulus") || user_gave("walls.poisson_ratio"));
  if (!youngs.is_null() && !curved && !given_here("youngs_modulus")) youngs = nullptr;
  if (!youngs.is_null()) {
    const double e = youngs.get<double>();
    require(curved, origin, key("youngs_modulus"), "applies to the hertz and dmt laws; the linear law takes " + key("stiffness"));
    require(e > 0, origin, key("youngs_modulus"), "must be > 0, got " + num(e));
    if (own_youngs) {
      require(!user_gave(key("stiffness")), origin, key("stiffness"),
              "is given with " + key("youngs_modulus") + ", which sets it (k_n = 4/3 E / (2 (1 - nu^2))); give one of the two");
      p.stiffness = 4.0 / 3.0 * e / (2 * (1 - nu * nu));
      r[section]["stiffness"] = p.stiffness;
    }
  }
  p.surface_energy = p.normal == NormalModel::dmt || given_here("surface_energy") ? value("surface_energy").get<double>() : 0;
  require(p.surface_energy >= 0, origin, key("surface_energy"), "must be >= 0, got " + num(p.surface_energy));
  require(p.surface_energy == 0 || p.normal == NormalModel::dmt, origin, key("surface_energy"),
          "applies to the dmt law only (" + key("normal") + " is " + name_of(p.normal) + ")");

  const json kt = p.tangential != TangentialModel::dashpot || given_here("tangential_stiffness") ? value("tangential_stiffness") : json();
  if (p.tangential == TangentialModel::dashpot) {
    require(kt.is_null(), origin, key("tangential_stiffness"), "applies to the spring and mindlin laws; the dashpot has no spring");
  } else if (p.tangential == TangentialModel::spring) {
    if (!kt.is_null()) p.tangential_stiffness = kt.get<double>();
    else if (!curved) p.tangential_stiffness = 2.0 / 7.0 * p.stiffness;
    else
      throw ScenarioError(origin + ": key '" + key("tangential_stiffness") + "' is needed: with " + key("normal") + " " +
                          name_of(p.normal) + " k_n has other units than k_t, so 2/7 k_n is no default; or use mindlin");
  } else {
    require(curved, origin, key("tangential"), "mindlin needs a curved contact (" + key("normal") + " hertz or dmt)");
    if (!kt.is_null()) {
      p.tangential_stiffness = kt.get<double>();
    } else {
      require(!youngs.is_null(), origin, key("tangential_stiffness"), "is needed with mindlin, or " + key("youngs_modulus") + " to derive it");
      // 8 G_eff, G_eff = G / (2 (2 - nu)) for two grains of one material, G = E / (2 (1 + nu)).
      const double g = youngs.get<double>() / (2 * (1 + nu));
      p.tangential_stiffness = 8 * g / (2 * (2 - nu));
    }
  }
  if (p.tangential != TangentialModel::dashpot)
    require(p.tangential_stiffness > 0, origin, key("tangential_stiffness"), "must be > 0, got " + num(p.tangential_stiffness));

  auto rolling_value = [&](const std::string& name) {
    return p.rolling == RollingModel::sds || given_here(name) ? value(name).get<double>() : 0.0;
  };
  p.rolling_stiffness = rolling_value("rolling_stiffness");
  p.rolling_damping = rolling_value("rolling_damping");
  p.rolling_friction = rolling_value("rolling_friction");
  for (const char* name : {"rolling_stiffness", "rolling_damping", "rolling_friction"}) {
    const double v = rolling_value(name);
    require(v >= 0, origin, key(name), "must be >= 0, got " + num(v));
    require(v == 0 || p.rolling == RollingModel::sds, origin, key(name), "applies to rolling sds (" + key("rolling") + " is none)");
  }
  if (p.rolling == RollingModel::sds)
    require(p.rolling_stiffness > 0, origin, key("rolling_stiffness"), "must be > 0 with rolling sds, got 0");

  // Resolved, so that what is written is what ran (fingerprint_form leaves the paper's out).
  r[section]["normal"] = name_of(p.normal), r[section]["tangential"] = name_of(p.tangential), r[section]["rolling"] = name_of(p.rolling);
  r[section]["youngs_modulus"] = youngs, r[section]["poisson_ratio"] = nu, r[section]["surface_energy"] = p.surface_energy;
  r[section]["tangential_stiffness"] = p.tangential == TangentialModel::dashpot ? json(nullptr) : json(p.tangential_stiffness);
  r[section]["rolling_stiffness"] = p.rolling_stiffness, r[section]["rolling_damping"] = p.rolling_damping;
  r[section]["rolling_friction"] = p.rolling_friction;
}

}  // namespace silo::scenario_detail
