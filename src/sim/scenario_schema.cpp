#include "src/sim/scenario_schema.h"

#include "src/core/edit_distance.h"

#include <algorithm>
#include <sstream>

namespace silo::scenario_detail {

const std::vector<Key>& schema() {
  static const std::vector<Key> keys = {
      {"name", Kind::String, "", "scenario name (defaults to the file name)"},
      {"description", Kind::String, "", "free text: what the scenario is for, what it trades away"},
      {"silo.width", Kind::Number, 40.0, "W, distance between the side walls"},
      {"silo.outlet.width", Kind::Number, 10.0, "D, outlet width"},
      {"silo.outlet.center", Kind::OptionalNumber, nullptr, "e, outlet centre measured from the base centre (give e or s)"},
      {"silo.outlet.gap_to_right_wall", Kind::OptionalNumber, nullptr, "s, gap between the outlet's right corner and the right wall (give e or s)"},
      {"silo.base.grain_diameter", Kind::Number, 0.0,
       "0: a flat base; > 0: a rough base, a row of fixed discs of this diameter centred on y = 0, touching, from the left wall; the open outlet cuts out those reaching into it", false},
      {"silo.obstacles", Kind::ObstacleList, nullptr,
       "fixed obstacles in the silo (x from the base centre, y above the base): discs {\"x\", \"y\", \"diameter\"} and plates {\"from\": [x, y], \"to\": [x, y], \"thickness\" (default 0)}, any number: inserts above the outlet", false},
      {"silo.hopper.angle", Kind::OptionalNumber, nullptr,
       "a hopper: its walls' angle from the vertical in degrees, (0, 90]; they rise from the outlet's corners to the side walls, which begin there (90: the flat base)", false},
      {"silo.fill_height", Kind::OptionalNumber, nullptr, "H, settled fill height; sets grains.count (give one of the two)"},
      {"grains.count", Kind::Integer, 13200, "N, number of grains"},
      {"grains.diameter", Kind::Number, 1.0, "mean diameter d"},
      {"grains.polydispersity", Kind::Number, 0.1, "diameters uniform in d(1 +- p)"},
      {"grains.density", Kind::Number, 1.0, "rho; disc mass rho pi r^2"},
      {"grains.size_distribution", Kind::String, "uniform_diameter",
       "uniform_diameter (the paper's reading), uniform_area (d^2 uniform), or gaussian (sd p d / 2, truncated at d(1 +- p))", false},
      {"grains.species", Kind::SpeciesList, nullptr,
       "several species: [{\"name\", \"fraction\", and any of diameter, polydispersity, size_distribution, density and the "
       "material keys of contact.* (stiffness, youngs_modulus, poisson_ratio, restitution, friction, tangential_damping_ratio, "
       "tangential_stiffness, surface_energy, rolling_stiffness, rolling_damping, rolling_friction)}, ...]; what an entry leaves "
       "out is grains.* and contact.*; two species meet by the mixing rules (docs/MATERIALS.md)", false},
      {"contact.pairs", Kind::PairList, nullptr,
       "with grains.species: [{\"species\": [a, b], and material keys}, ...], the contact of two species where the mixing rules "
       "should not set it", false},
      {"contact.stiffness", Kind::Number, 1e6, "k_n, grain-grain"},
      {"contact.restitution", Kind::Number, 0.9, "e_n, grain-grain, in (0, 1]"},
      {"contact.friction", Kind::Number, 0.4, "mu_p, grain-grain"},
      {"contact.tangential_damping_ratio", Kind::Number, 1.0, "gamma_t / gamma_n, grain-grain"},
      {"contact.normal", Kind::String, "linear",
       "normal law: linear (the paper's Eq. 1), hertz (F = k_n sqrt(R_e delta) delta) or dmt (hertz with an adhesive pull 4 pi w R_e)", false},
      {"contact.youngs_modulus", Kind::OptionalNumber, nullptr,
       "E, with hertz or dmt: k_n = 4/3 E / (2 (1 - nu^2)) for two grains of this material, and mindlin's 8 G_eff (give E or contact.stiffness)", false},
      {"contact.poisson_ratio", Kind::Number, 0.3, "nu, with contact.youngs_modulus", false},
      {"contact.surface_energy", Kind::Number, 0.0, "w of dmt: the pull-off force 4 pi w R_e while the grains touch", false},
      {"contact.tangential", Kind::String, "dashpot",
       "tangential law: dashpot (the paper's Eq. 3, no memory), spring (Cundall-Strack: a spring on the tangential displacement, kept per contact) or mindlin (the spring with k_t a, a the contact radius)", false},
      {"contact.tangential_stiffness", Kind::OptionalNumber, nullptr,
       "k_t of spring (default 2/7 k_n), or mindlin's factor of a (default 8 G_eff from contact.youngs_modulus)", false},
      {"contact.rolling", Kind::String, "none", "rolling resistance: none, or sds (a rolling spring-dashpot-slider)", false},
      {"contact.rolling_stiffness", Kind::Number, 0.0, "k_r of sds", false},
      {"contact.rolling_damping", Kind::Number, 0.0, "gamma_r of sds", false},
      {"contact.rolling_friction", Kind::Number, 0.0, "mu_r of sds: the rolling force is capped by mu_r |F_n|", false},
      {"walls.stiffness", Kind::OptionalNumber, nullptr, "k_n against walls (default: contact.stiffness)"},
      {"walls.restitution", Kind::OptionalNumber, nullptr, "e_n against walls (default: contact.restitution)"},
      {"walls.friction", Kind::OptionalNumber, nullptr, "mu_p against walls (default: contact.friction)"},
      {"walls.tangential_damping_ratio", Kind::OptionalNumber, nullptr, "gamma_t / gamma_n against walls (default: contact's)"},
      {"walls.normal", Kind::OptionalString, nullptr, "normal law against walls (default: contact.normal)", false, "linear"},
      {"walls.youngs_modulus", Kind::OptionalNumber, nullptr, "E against walls (default: contact's)", false},
      {"walls.poisson_ratio", Kind::OptionalNumber, nullptr, "nu against walls (default: contact's)", false, 0.3},
      {"walls.surface_energy", Kind::OptionalNumber, nullptr, "w of dmt against walls (default: contact's)", false, 0.0},
      {"walls.tangential", Kind::OptionalString, nullptr, "tangential law against walls (default: contact.tangential)", false, "dashpot"},
      {"walls.tangential_stiffness", Kind::OptionalNumber, nullptr, "k_t against walls (default: as contact's)", false},
      {"walls.rolling", Kind::OptionalString, nullptr, "rolling resistance against walls (default: contact.rolling)", false, "none"},
      {"walls.rolling_stiffness", Kind::OptionalNumber, nullptr, "k_r against walls (default: contact's)", false, 0.0},
      {"walls.rolling_damping", Kind::OptionalNumber, nullptr, "gamma_r against walls (default: contact's)", false, 0.0},
      {"walls.rolling_friction", Kind::OptionalNumber, nullptr, "mu_r against walls (default: contact's)", false, 0.0},
      {"rigid.velocity_iterations", Kind::Integer, 8, "box2d_rigid only: Box2D's velocity iterations per step"},
      {"rigid.position_iterations", Kind::Integer, 3, "box2d_rigid only: Box2D's position iterations per step"},
      {"rigid.restitution_threshold", Kind::Number, 1.0, "box2d_rigid only: impacts slower than this are perfectly inelastic (Box2D's default)"},
      {"gravity", Kind::Number, 1.0, "g (the unit of acceleration)"},
      {"time.dt", Kind::Number, 1e-4, "integration time step"},
      {"time.transient", Kind::Number, 50.0, "time after the outlet opens before sampling starts"},
      {"time.duration", Kind::Number, 100.0, "sampling time (paper: 10000 snapshots every 100 steps)"},
      {"time.sample_every", Kind::Integer, 100, "steps between snapshots"},
      {"time.jam_after", Kind::Number, 5.0, "no grain through the open outlet for this long: the member is jammed and ends"},
      {"clogging.avalanches", Kind::Integer, 0,
       "0: a clog ends the member (time.jam_after); > 0: the clogging protocol, which replaces the transient and the sampling: each clog is recorded with its arch and broken by a pulse, until this many avalanches (or clogging.max_time)", false},
      {"clogging.detect_time", Kind::Number, 2.0, "a clog: no grain through the outlet for this long, with the grains near it at rest", false},
      {"clogging.rest_speed", Kind::Number, 0.05, "at rest: every grain within D of the outlet's centre, below y = D, slower than this (where there is none, every grain in the silo)", false},
      {"clogging.max_time", Kind::Number, 1000.0, "the protocol ends here (time after the outlet opened) if the avalanches have not", false},
      {"clogging.pulse.speed", Kind::Number, 2.0, "the unclog: this upward speed added to every grain over the outlet (its corners' grains too: centres within a diameter beyond them), below clogging.pulse.height", false},
      {"clogging.pulse.height", Kind::OptionalNumber, nullptr, "the unclog's region reaches this high above the outlet (default 3 D: a shorter one often leaves the arch to re-form)", false},
      {"filling.max_settle_time", Kind::Number, 60.0, "longest settling with the outlet closed"},
      {"filling.settled_kinetic_energy", Kind::Number, 1e-3, "settling ends when mean kinetic energy per grain is below this"},
      {"filling.lattice_spacing", Kind::Number, 1.02, "initial triangular lattice spacing / largest diameter; < 1 overlaps (relaxed first)"},
      {"filling.relax_speed", Kind::Number, 1.0, "speed cap while an overlapping filling relaxes"},
      {"filling.method", Kind::String, "lattice",
       "lattice (the loose triangular lattice, settled) or poured (random non-overlapping places at solid fraction 0.45, poured onto the base)", false},
      {"reinsertion.below", Kind::Number, 6.0, "h_e: grains below y = -h_e re-enter at the top"},
      {"sampling.bin_width", Kind::Number, 1.0, "w, width of the Heaviside bins"},
      {"sampling.profile_height", Kind::Number, 0.0, "y of the outlet profile"},
      {"sampling.field_top", Kind::Number, 60.0, "the 2D field (field.csv) spans the silo from y = 0 to here; 0: no field"},
      {"sampling.phi_kernel", Kind::String, "centre",
       "outlet phi: centre (Eq. 6: a disc's whole area in the bin of its centre, so phi may exceed 1 by a wall) or area (the disc's area inside each bin)", false},
      {"sampling.field_kernel", Kind::String, "heaviside", "coarse-graining kernel of the 2D field: heaviside (the paper's) or lucy"},
      {"ensemble.members", Kind::Integer, 50, "number of independent data sets (initial fillings)"},
      {"ensemble.seed", Kind::Integer, 1, "master seed; member k uses a seed derived from it"},
      {"effects.gravity", Kind::OptionalBool, nullptr, "effect on/off (default: inferred, on when gravity > 0)"},
      {"effects.normal_damping", Kind::OptionalBool, nullptr, "the normal dashpot (default: on when a restitution is < 1)"},
      {"effects.friction", Kind::OptionalBool, nullptr, "the tangential force (default: on when friction > 0 with damping)"},
      {"effects.rotation", Kind::OptionalBool, nullptr, "integrate spins (default: on with friction; off with friction: grains slide without spinning)"},
      {"effects.polydispersity", Kind::OptionalBool, nullptr, "unequal grains (default: on when sizes differ)"},
      {"effects.walls", Kind::OptionalBool, nullptr, "wall contacts (default: on when there are walls)"},
      {"effects.outlet", Kind::OptionalBool, nullptr, "silo: open the outlet after settling (default on; off: a closed silo)"},
      {"effects.reinsertion", Kind::OptionalBool, nullptr, "silo: grains below -h_e re-enter (default on; off: they are removed)"},
      {"effects.sampling", Kind::OptionalBool, nullptr, "silo: sample the outlet profile (default on)"},
      {"scene.grains", Kind::GrainList, nullptr,
       "explicit scene: [{x, y, vx, vy, omega, diameter, id}, ...] instead of a filled silo (vx.. default 0, diameter grains.diameter)"},
      {"scene.walls", Kind::WallList, nullptr, "explicit scene: wall segments [{\"from\": [x, y], \"to\": [x, y]}, ...]"},
      {"scene.box.left", Kind::OptionalNumber, nullptr, "explicit scene: a box of four walls (give all four sides)"},
      {"scene.box.right", Kind::OptionalNumber, nullptr, "explicit scene: right side of the box"},
      {"scene.box.bottom", Kind::OptionalNumber, nullptr, "explicit scene: bottom of the box"},
      {"scene.box.top", Kind::OptionalNumber, nullptr, "explicit scene: top of the box"},
  };
  return keys;
}

const Key* find_key(const std::string& path) {
  for (const auto& k : schema())
    if (k.path == path) return &k;
  return nullptr;
}

bool is_object_prefix(const std::string& path) {
  for (const auto& k : schema())
    if (k.path.size() > path.size() && k.path.compare(0, path.size(), path) == 0 && k.path[path.size()] == '.')
      return true;
  return false;
}

std::string last_segment(const std::string& p) {
  const auto dot = p.rfind('.');
  return dot == std::string::npos ? p : p.substr(dot + 1);
}

// "unknown key 'silo.outlet.widht' (did you mean 'silo.outlet.width'?)"
std::string unknown_key_message(const std::string& path) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& k : schema()) {
    // Compare whole paths, and the last segment alone (a right name in the wrong section).
    const std::size_t d = std::min(edit_distance(path, k.path), edit_distance(last_segment(path), last_segment(k.path)) + 1);
    if (d < best_d) best_d = d, best = k.path;
  }
  std::string msg = "unknown key '" + path + "'";
  if (best_d <= std::max<std::size_t>(2, path.size() / 4)) msg += " (did you mean '" + best + "'?)";
  return msg;
}

std::string type_name(const json& v) { return v.type_name(); }

// A list entry's field that is not one of `fields`: refused, with the nearest field and the list.
void refuse_unknown_field(const std::string& origin, const std::string& at, const std::string& field,
                          const std::vector<std::string>& fields) {
  std::string best, list;
  std::size_t best_d = 1000;
  for (const auto& c : fields) {
    if (edit_distance(field, c) < best_d) best_d = edit_distance(field, c), best = c;
    list += (list.empty() ? "" : ", ") + c;
  }
  throw ScenarioError(origin + ": unknown field '" + field + "' in '" + at + "'" + (best_d <= 2 ? " (did you mean '" + best + "'?)" : "") +
                      "; fields: " + list);
}

// One entry of grains.species or contact.pairs: an object of known fields, each of its type.
void check_species_entry(const json& e, const std::string& at, bool species, const std::string& origin) {
  if (!e.is_object()) throw ScenarioError(origin + ": '" + at + "' must be an object, got " + type_name(e));
  std::vector<std::string> fields = species_material_fields();
  const std::vector<std::string> own = species ? std::vector<std::string>{"name", "fraction", "diameter", "polydispersity", "size_distribution", "density"}
                                               : std::vector<std::string>{"species"};
  fields.insert(fields.begin(), own.begin(), own.end());
  for (auto f = e.begin(); f != e.end(); ++f) {
    if (std::find(fields.begin(), fields.end(), f.key()) == fields.end()) refuse_unknown_field(origin, at, f.key(), fields);
    const json& x = f.value();
    const std::string what = at + "." + f.key();
    auto bad = [&](const std::string& want) {
      throw ScenarioError(origin + ": '" + what + "' must be " + want + ", got " + x.dump(-1, ' ', false, json::error_handler_t::replace));
    };
    if (f.key() == "name" || f.key() == "size_distribution") {
      if (!x.is_string()) bad("a string");
    } else if (f.key() == "species") {
      if (!(x.is_array() && x.size() == 2 && x[0].is_string() && x[1].is_string())) bad("two species' names [a, b]");
    } else if (!x.is_number() || !std::isfinite(x.get<double>())) {
      bad("a finite number");
    }
  }
  for (const char* req : species ? std::vector<const char*>{"name", "fraction"} : std::vector<const char*>{"species"})
    if (!e.contains(req)) throw ScenarioError(origin + ": '" + at + "' needs '" + req + "'");
}

void check_type(const Key& key, const json& v, const std::string& origin) {
  auto fail = [&](const std::string& want) {
    throw ScenarioError(origin + ": key '" + key.path + "' must be " + want + ", got " + type_name(v) +
                        (v.is_null() ? std::string() : " " + v.dump(-1, ' ', false, json::error_handler_t::replace)));
  };
  switch (key.kind) {
    case Kind::String:
      if (!v.is_string()) fail("a string");
      break;
    case Kind::OptionalString:
      if (!v.is_null() && !v.is_string()) fail("a string");
      break;
    case Kind::OptionalBool:
      if (!v.is_null() && !v.is_boolean()) fail("true or false");
      break;
    case Kind::OptionalNumber:
      if (v.is_null()) break;
      [[fallthrough]];
    case Kind::Number:
      if (!v.is_number()) fail("a number");
      if (!std::isfinite(v.get<double>())) fail("a finite number");
      break;
    case Kind::GrainList:
    case Kind::WallList: {
      if (v.is_null()) break;
      if (!v.is_array()) fail("a list");
      const bool grains = key.kind == Kind::GrainList;
      const std::vector<std::string> fields =
          grains ? std::vector<std::string>{"x", "y", "vx", "vy", "omega", "diameter", "id"} : std::vector<std::string>{"from", "to"};
      for (std::size_t k = 0; k < v.size(); ++k) {
        const std::string at = key.path + "[" + std::to_string(k) + "]";
        if (!v[k].is_object()) throw ScenarioError(origin + ": '" + at + "' must be an object, got " + type_name(v[k]));
        for (auto f = v[k].begin(); f != v[k].end(); ++f) {
          if (std::find(fields.begin(), fields.end(), f.key()) == fields.end()) refuse_unknown_field(origin, at, f.key(), fields);
          const json& x = f.value();
          if (grains) {
            const bool ok = f.key() == "id" ? (x.is_number_unsigned() || (x.is_number_integer() && x.get<long long>() >= 0))
                                             : (x.is_number() && std::isfinite(x.get<double>()));
            if (!ok)
              throw ScenarioError(origin + ": '" + at + "." + f.key() + "' must be " +
                                  (f.key() == "id" ? "an integer >= 0" : "a finite number") + ", got " +
                                  x.dump(-1, ' ', false, json::error_handler_t::replace));
          } else if (!(x.is_array() && x.size() == 2 && x[0].is_number() && x[1].is_number() &&
                       std::isfinite(x[0].get<double>()) && std::isfinite(x[1].get<double>()))) {
            throw ScenarioError(origin + ": '" + at + "." + f.key() + "' must be a point [x, y], got " +
                                x.dump(-1, ' ', false, json::error_handler_t::replace));
          }
        }
        for (const char* req : grains ? std::vector<const char*>{"x", "y"} : std::vector<const char*>{"from", "to"})
          if (!v[k].contains(req)) throw ScenarioError(origin + ": '" + at + "' needs '" + req + "'");
      }
      break;
    }
    case Kind::ObstacleList:
      if (v.is_null()) break;
      if (!v.is_array()) fail("a list");
      for (std::size_t k = 0; k < v.size(); ++k) {
        const std::string at = key.path + "[" + std::to_string(k) + "]";
        if (!v[k].is_object()) throw ScenarioError(origin + ": '" + at + "' must be an object, got " + type_name(v[k]));
        // A plate names from, to or thickness; any other entry is a disc {x, y, diameter}.
        const bool plate = v[k].contains("from") || v[k].contains("to") || v[k].contains("thickness");
        const std::vector<std::string> fields = plate ? std::vector<std::string>{"from", "to", "thickness"}
                                                      : std::vector<std::string>{"x", "y", "diameter"};
        auto finite = [](const json& x) { return x.is_number() && std::isfinite(x.get<double>()); };
        for (auto f = v[k].begin(); f != v[k].end(); ++f) {
          if (std::find(fields.begin(), fields.end(), f.key()) == fields.end()) refuse_unknown_field(origin, at, f.key(), fields);
          const bool point = f.key() == "from" || f.key() == "to";
          if (point ? !(f.value().is_array() && f.value().size() == 2 && finite(f.value()[0]) && finite(f.value()[1]))
                    : !finite(f.value()))
            throw ScenarioError(origin + ": '" + at + "." + f.key() + "' must be " + (point ? "[x, y], two finite numbers" : "a finite number") +
                                ", got " + f.value().dump(-1, ' ', false, json::error_handler_t::replace));
        }
        for (const std::string& req : fields)
          if (req != "thickness" && !v[k].contains(req)) throw ScenarioError(origin + ": '" + at + "' needs '" + req + "'");
      }
      break;
    case Kind::SpeciesList:
    case Kind::PairList:
      if (v.is_null()) break;
      if (!v.is_array() || v.empty()) fail("a non-empty list");
      for (std::size_t k = 0; k < v.size(); ++k)
        check_species_entry(v[k], key.path + "[" + std::to_string(k) + "]", key.kind == Kind::SpeciesList, origin);
      break;
    case Kind::Integer:
      if (!v.is_number_integer()) {
        if (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>() && std::fabs(v.get<double>()) < 9e15) break;
        fail("an integer");
      }
      break;
  }
}

// Walks the user's JSON: every leaf must be a known key of the right type.
void check_tree(const json& node, const std::string& prefix, const std::string& origin) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string path = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (const Key* key = find_key(path)) {
      check_type(*key, it.value(), origin);
    } else if (is_object_prefix(path)) {
      if (!it.value().is_object())
        throw ScenarioError(origin + ": key '" + path + "' must be an object (a section), got " + type_name(it.value()));
      check_tree(it.value(), path, origin);
    } else {
      throw ScenarioError(origin + ": " + unknown_key_message(path));
    }
  }
}

json::json_pointer pointer_of(const std::string& path) {
  std::string p = "/" + path;
  std::replace(p.begin(), p.end(), '.', '/');
  return json::json_pointer(p);
}

double number_at(const json& j, const std::string& path) { return j.at(pointer_of(path)).get<double>(); }

void require(bool ok, const std::string& origin, const std::string& path, const std::string& why) {
  if (!ok) throw ScenarioError(origin + ": key '" + path + "' " + why);
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace silo::scenario_detail

namespace silo {

nlohmann::json fingerprint_form(const nlohmann::json& resolved) {
  nlohmann::json f = resolved;
  for (const auto& k : scenario_detail::schema()) {
    if (k.fingerprinted_at_default) continue;
    const auto at = scenario_detail::pointer_of(k.path);
    if (!f.contains(at) || f.at(at) != (k.neutral.is_null() ? k.default_value : k.neutral)) continue;
    // The key, then each section it leaves empty: the form is the one before the key existed.
    for (auto p = at; !p.empty() && (p == at || f.at(p).empty()); p = p.parent_pointer()) f[p.parent_pointer()].erase(p.back());
  }
  return f;
}

const std::vector<KeyInfo>& scenario_keys() {
  static const std::vector<KeyInfo> info = [] {
    std::vector<KeyInfo> v;
    for (const auto& k : scenario_detail::schema()) v.push_back({k.path, k.default_value, k.help});
    return v;
  }();
  return info;
}

}  // namespace silo
