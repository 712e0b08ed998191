#include "src/sim/scenario.h"

#include "src/sim/scenario_schema.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "src/sim/filling.h"
#include "src/core/grain_state.h"
#include "src/core/time_step.h"

namespace silo {
namespace {

using namespace scenario_detail;

// Parses JSON, rejecting duplicate keys (nlohmann would silently keep the last one).
json parse_json_text(const std::string& text, const std::string& origin) {
  std::vector<std::set<std::string>> keys_at_depth;
  std::string duplicate;
  auto cb = [&](int depth, json::parse_event_t event, json& parsed) {
    const auto d = static_cast<std::size_t>(depth);
    if (event == json::parse_event_t::object_start) {
      if (keys_at_depth.size() <= d) keys_at_depth.resize(d + 1);
      keys_at_depth[d].clear();
    } else if (event == json::parse_event_t::key && d >= 1 && d - 1 < keys_at_depth.size()) {
      if (!keys_at_depth[d - 1].insert(parsed.get<std::string>()).second && duplicate.empty())
        duplicate = parsed.get<std::string>();
    }
    return true;
  };
  json j;
  try {
    j = json::parse(text, cb);
  } catch (const json::parse_error& e) {
    // Convert the byte offset into line and column.
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') ++line, col = 1;
      else ++col;
    }
    std::string what = e.what();
    if (auto pos = what.find("syntax error"); pos != std::string::npos) what = what.substr(pos);
    throw ScenarioError(origin + ":" + std::to_string(line) + ":" + std::to_string(col) + ": malformed JSON: " + what);
  } catch (const json::exception& e) {  // e.g. out_of_range: a number too large for a double
    std::string what = e.what();
    if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
    throw ScenarioError(origin + ": malformed JSON: " + what);
  }
  if (!duplicate.empty()) throw ScenarioError(origin + ": key '" + duplicate + "' appears twice in the same section");
  if (!j.is_object()) throw ScenarioError(origin + ": a scenario must be a JSON object, got " + type_name(j));
  return j;
}

// `overridden`: the keys earlier overrides set (they are the user's too, not the file's).
void apply_override(json& user, const std::string& assignment, std::set<std::string>& overridden) {
  const std::string origin = "--set " + assignment;
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ScenarioError(origin + ": expected KEY=VALUE, e.g. --set grains.count=2000");
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  const Key* key = find_key(path);
  if (!key) {
    if (is_object_prefix(path)) throw ScenarioError(origin + ": '" + path + "' is a section, not a key");
    throw ScenarioError(origin + ": " + unknown_key_message(path));
  }
  json value;
  try {
    value = json::parse(text);
  } catch (const json::out_of_range&) {
    throw ScenarioError(origin + ": the value of '" + path + "' is a number too large for a double");
  } catch (const json::parse_error&) {
    value = text;  // a bare word is a string
    try {
      (void)value.dump();  // results are JSON: the text must be valid UTF-8
    } catch (const json::type_error&) {
      throw ScenarioError(origin + ": the value of '" + path + "' is not valid UTF-8 text");
    }
  }
  check_type(*key, value, origin);
  // Two keys that give one quantity two ways: an override of one replaces the file's other, as a
  // sweep's outlet replaces the base's (e = (W - D)/2 - s; the fill height sets the count).
  static const std::pair<const char*, const char*> kEitherOr[] = {
      {"silo.outlet.center", "silo.outlet.gap_to_right_wall"}, {"silo.fill_height", "grains.count"}};
  for (const auto& [a, b] : kEitherOr)
    for (const auto& [mine, other] : {std::pair{a, b}, std::pair{b, a}})
      if (path == mine && !value.is_null() && user.contains(pointer_of(other)) && !overridden.count(other)) {
        const std::string o = other;
        const auto dot = o.rfind('.');
        json& parent = dot == std::string::npos ? user : user.at(pointer_of(o.substr(0, dot)));
        parent.erase(o.substr(dot == std::string::npos ? 0 : dot + 1));
      }
  user[pointer_of(path)] = value;
  overridden.insert(path);
}

ContactParams contact_from(const json& j, const std::string& section, const ContactParams* fallback) {
  auto get = [&](const std::string& name, double ContactParams::*field) {
    const json& v = j.at(pointer_of(section + "." + name));
    return v.is_null() ? fallback->*field : v.get<double>();
  };
  ContactParams p;
  p.stiffness = get("stiffness", &ContactParams::stiffness);
  p.restitution = get("restitution", &ContactParams::restitution);
  p.friction = get("friction", &ContactParams::friction);
  p.tangential_damping_ratio = get("tangential_damping_ratio", &ContactParams::tangential_damping_ratio);
  return p;
}

// The explicit scene: its grains, walls and box, and the silo keys it must not be given.
void parse_scene(const json& user, const json& r, Scenario& s, const std::string& origin) {
  // Keys of the silo protocol have no meaning here; giving one is a mistake worth naming.
  for (const auto& k : schema()) {
    const bool silo_only = k.path.rfind("silo.", 0) == 0 || k.path.rfind("filling.", 0) == 0 ||
                           k.path.rfind("reinsertion.", 0) == 0 || k.path.rfind("sampling.", 0) == 0 ||
                           k.path.rfind("clogging.", 0) == 0 ||
                           k.path == "grains.count" || k.path == "grains.polydispersity" || k.path == "time.transient" ||
                           k.path == "time.sample_every" || k.path == "time.jam_after" || k.path == "ensemble.members" ||
                           k.path == "ensemble.seed";
    if (silo_only && user.contains(pointer_of(k.path)))
      throw ScenarioError(origin + ": key '" + k.path + "' belongs to the silo protocol and does not apply to an "
                          "explicit scene (scene.*); remove it");
  }
  const json& grains = r.at(pointer_of("scene.grains"));
  require(grains.is_array() && !grains.empty(), origin, "scene.grains", "must list at least one grain in an explicit scene");
  std::set<std::uint32_t> ids;
  for (std::size_t k = 0; k < grains.size(); ++k) {
    const json& g = grains[k];
    const std::string at = "scene.grains[" + std::to_string(k) + "]";
    SceneGrain sg;
    sg.x = g.at("x").get<double>(), sg.y = g.at("y").get<double>();
    sg.vx = g.value("vx", 0.0), sg.vy = g.value("vy", 0.0), sg.omega = g.value("omega", 0.0);
    sg.diameter = g.value("diameter", s.grains.diameter);
    require(sg.diameter > 0, origin, at + ".diameter", "must be > 0, got " + num(sg.diameter));
    const std::uint64_t id = g.contains("id") ? g.at("id").get<std::uint64_t>() : k;
    require(id <= 0xffffffffULL, origin, at + ".id", "must fit in 32 bits");
    sg.id = static_cast<std::uint32_t>(id);
    require(ids.insert(sg.id).second, origin, at + ".id", "= " + std::to_string(sg.id) + " is used twice");
    s.scene.grains.push_back(sg);
  }
  // Two grains at one point have no contact normal, and an overlap deeper than the stability
  // monitor allows stops the run at its first check: both are refused here, naming the pair.
  // Sweep and prune along x: only grains closer in x than the largest diameter are compared.
  std::vector<std::size_t> by_x(s.scene.grains.size());
  double d_max = 0;
  for (std::size_t k = 0; k < by_x.size(); ++k) by_x[k] = k, d_max = std::max(d_max, s.scene.grains[k].diameter);
  std::sort(by_x.begin(), by_x.end(), [&](std::size_t a, std::size_t b) { return s.scene.grains[a].x < s.scene.grains[b].x; });
  for (std::size_t a = 0; a < by_x.size(); ++a)
    for (std::size_t b = a + 1; b < by_x.size() && s.scene.grains[by_x[b]].x - s.scene.grains[by_x[a]].x < d_max; ++b) {
      const std::size_t i = std::min(by_x[a], by_x[b]), j = std::max(by_x[a], by_x[b]);
      const SceneGrain &gi = s.scene.grains[i], &gj = s.scene.grains[j];
      const double dist = std::hypot(gj.x - gi.x, gj.y - gi.y);
      const double overlap = (gi.diameter + gj.diameter) / 2 - dist;
      const double allowed = kMaxOverlapFraction * std::min(gi.diameter, gj.diameter) / 2;
      const std::string pair = "scene.grains[" + std::to_string(i) + "] (id " + std::to_string(gi.id) + ") and scene.grains[" +
                               std::to_string(j) + "] (id " + std::to_string(gj.id) + ")";
      if (dist == 0) throw ScenarioError(origin + ": " + pair + " are at the same point (" + num(gi.x) + ", " + num(gi.y) + ")");
      if (overlap > allowed)
        throw ScenarioError(origin + ": " + pair + " overlap by " + num(overlap) + ", more than " + num(kMaxOverlapFraction) +
                            " of the smaller radius (" + num(allowed) + "): the run would stop at once");
    }
  const json& walls = r.at(pointer_of("scene.walls"));
  if (walls.is_array())
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const json& w = walls[k];
      SceneWall sw{w["from"][0].get<double>(), w["from"][1].get<double>(), w["to"][0].get<double>(), w["to"][1].get<double>()};
      require(sw.x0 != sw.x1 || sw.y0 != sw.y1, origin, "scene.walls[" + std::to_string(k) + "]",
              "has zero length (from and to are the same point)");
      s.scene.walls.push_back(sw);
    }
  int sides = 0;
  for (const char* side : {"left", "right", "bottom", "top"}) sides += !r.at(pointer_of(std::string("scene.box.") + side)).is_null();
  if (sides > 0) {
    require(sides == 4, origin, "scene.box", "needs all four of left, right, bottom and top");
    const double l = number_at(r, "scene.box.left"), rt = number_at(r, "scene.box.right");
    const double b = number_at(r, "scene.box.bottom"), tp = number_at(r, "scene.box.top");
    require(l < rt, origin, "scene.box.right", "must be greater than scene.box.left");
    require(b < tp, origin, "scene.box.top", "must be greater than scene.box.bottom");
    for (std::size_t k = 0; k < s.scene.grains.size(); ++k) {
      const SceneGrain& g = s.scene.grains[k];
      require(g.x > l && g.x < rt && g.y > b && g.y < tp, origin, "scene.grains[" + std::to_string(k) + "]",
              "lies outside scene.box");
    }
    s.scene.walls.push_back({l, b, rt, b});
    s.scene.walls.push_back({rt, b, rt, tp});
    s.scene.walls.push_back({rt, tp, l, tp});
    s.scene.walls.push_back({l, tp, l, b});
  }
  // A grain that overlaps a wall beyond what the stability monitor allows: refused like a pair.
  for (std::size_t k = 0; k < s.scene.grains.size(); ++k) {
    const SceneGrain& g = s.scene.grains[k];
    for (std::size_t w = 0; w < s.scene.walls.size(); ++w) {
      const SceneWall& sw = s.scene.walls[w];
      const double ax = sw.x1 - sw.x0, ay = sw.y1 - sw.y0;
      const double u = std::clamp(((g.x - sw.x0) * ax + (g.y - sw.y0) * ay) / (ax * ax + ay * ay), 0.0, 1.0);
      const double dist = std::hypot(sw.x0 + u * ax - g.x, sw.y0 + u * ay - g.y), r_g = g.diameter / 2;
      const double allowed = kMaxOverlapFraction * r_g;
      if (r_g - dist > allowed) {
        const std::size_t given = walls.is_array() ? walls.size() : 0;
        const std::string wall = w < given ? "scene.walls[" + std::to_string(w) + "]"
                                           : std::string("scene.box's ") + std::array{"bottom", "right", "top", "left"}[w - given];
        throw ScenarioError(origin + ": scene.grains[" + std::to_string(k) + "] (id " + std::to_string(g.id) + ") overlaps " +
                            wall + " by " + num(r_g - dist) + ", more than " + num(kMaxOverlapFraction) + " of its radius (" +
                            num(allowed) + "): the run would stop at once; move it at least " + num(r_g - allowed) +
                            " from the wall");
      }
    }
  }
  s.grains.count = static_cast<int>(s.scene.grains.size());
  s.ensemble.members = 1;
}

// A silo that cannot give a result is refused; one whose result would mean little is warned about.
void check_silo_makes_sense(Scenario& s, const std::string& origin) {
  const double d_min = s.grains.diameter * (1 - s.grains.polydispersity);
  if (s.effects.outlet) {
    require(s.gravity > 0, origin, "gravity", "is 0 in a silo with an open outlet: nothing drains (set effects.outlet = false for a closed box)");
    require(s.silo.outlet.width < s.silo.width, origin, "silo.outlet.width",
            "= silo.width (" + num(s.silo.width) + "): the outlet spans the whole base and there is no silo; make it narrower");
    require(s.silo.outlet.width > d_min, origin, "silo.outlet.width",
            "= " + num(s.silo.outlet.width) + " is narrower than the smallest grain (d(1 - p) = " + num(d_min) +
                "): no grain can pass");
  }
  if (s.clogging.on())
    require(s.effects.outlet && s.effects.reinsertion, origin, "clogging.avalanches",
            "needs an open outlet and reinsertion (effects.outlet, effects.reinsertion): the avalanches would drain the silo");
  if (s.effects.sampling) {
    require(s.time.duration >= s.time.dt * s.time.sample_every, origin, "time.duration",
            "= " + num(s.time.duration) + " is shorter than one snapshot (time.sample_every = " + std::to_string(s.time.sample_every) +
                " steps of " + num(s.time.dt) + "): the run would sample nothing; give at least " +
                num(s.time.dt * s.time.sample_every) + ", or effects.sampling = false");
    if (s.sampling.profile_height > s.silo.fill_height)
      s.warnings.push_back("sampling.profile_height = " + num(s.sampling.profile_height) + " lies above the fill (H ~ " +
                           num(s.silo.fill_height) + "): the profile will sample little or nothing");
  }
}

// Effects: each inferred from its parameters, or stated; a stated effect must agree with them.
// Off, an effect's coefficient is set to its neutral value in the resolved scenario (restitution
// 1, friction 0, gravity 0, polydispersity 0), so what is written is what ran.
void resolve_effects(const json& user, json& r, Scenario& s, const std::string& origin) {
  auto stated = [&](const char* name) -> std::optional<bool> {
    const auto ptr = pointer_of(std::string("effects.") + name);
    if (!user.contains(ptr) || user.at(ptr).is_null()) return std::nullopt;
    return user.at(ptr).get<bool>();
  };
  auto user_gave = [&](const std::string& path) { return user.contains(pointer_of(path)) && !user.at(pointer_of(path)).is_null(); };
  // An effect stated on against its parameters, or stated off while its parameters are given.
  auto settle = [&](const char* name, bool inferred, const std::string& why_off, const std::vector<std::string>& params) {
    const auto st = stated(name);
    if (!st) return inferred;
    if (*st && !inferred)
      throw ScenarioError(origin + ": key 'effects." + name + "' is on, but " + why_off);
    if (!*st)
      for (const auto& p : params)
        if (user_gave(p))
          throw ScenarioError(origin + ": key 'effects." + name + "' is off, but '" + p +
                              "' is given for it; remove one of the two");
    return *st;
  };
  Effects& fx = s.effects;
  const bool scene = s.scene.given;
  fx.gravity = settle("gravity", s.gravity > 0, "gravity is 0", {"gravity"});
  // Every contact the scene has: its species' pairs and their walls (one species: contact, walls).
  std::vector<ContactParams*> contacts = {&s.contact, &s.walls};
  if (s.several_species()) {
    for (auto& p : s.pair_contact) contacts.push_back(&p);
    for (auto& sp : s.species) contacts.push_back(&sp.walls);
  }
  const bool damped = std::any_of(contacts.begin(), contacts.end(), [](const ContactParams* p) { return p->restitution < 1; });
  fx.normal_damping = settle("normal_damping", damped, "every restitution is 1 (no damping)",
                             {"contact.restitution", "walls.restitution"});
  // The paper's dashpot needs normal damping (gamma_t = ratio x gamma_n); a tangential spring does not.
  auto has_friction = [&](const ContactParams& p) {
    return p.friction > 0 && (p.tangential != TangentialModel::dashpot || (fx.normal_damping && p.tangential_damping_ratio > 0 && p.restitution < 1));
  };
  const bool rubs = std::any_of(contacts.begin(), contacts.end(), [&](const ContactParams* p) { return has_friction(*p); });
  fx.friction = settle("friction", rubs,
                       "there is no tangential force: it needs friction > 0, tangential_damping_ratio > 0 and normal "
                       "damping (gamma_t = ratio x gamma_n in the paper's law)",
                       {"contact.friction", "walls.friction", "contact.tangential_damping_ratio", "walls.tangential_damping_ratio"});
  const bool rolls = s.contact.rolling != RollingModel::none || s.walls.rolling != RollingModel::none;
  fx.rotation = settle("rotation", fx.friction || rolls, "nothing exerts a torque without a tangential force (effects.friction)", {});
  bool unequal = !s.several_species() && s.grains.polydispersity > 0, species_unequal = false;
  for (const auto& sp : s.species) {
    unequal = unequal || sp.polydispersity > 0;
    species_unequal = species_unequal || sp.diameter != s.species.front().diameter || sp.density != s.species.front().density;
  }
  unequal = unequal || species_unequal;
  if (scene)
    for (const auto& g : s.scene.grains) unequal = unequal || g.diameter != s.scene.grains.front().diameter;
  fx.polydispersity = settle("polydispersity", unequal, "every grain has the same diameter", {"grains.polydispersity"});
  if (species_unequal && !fx.polydispersity)
    throw ScenarioError(origin + ": key 'effects.polydispersity' is off, but the species differ in diameter or density");
  if (scene && unequal && !fx.polydispersity)
    throw ScenarioError(origin + ": key 'effects.polydispersity' is off, but the scene's grains differ in diameter");
  fx.walls = settle("walls", !scene || !s.scene.walls.empty(), "the scene has no walls", {"scene.walls", "scene.box.left"});
  if (!scene && !fx.walls) throw ScenarioError(origin + ": key 'effects.walls' cannot be off in a silo: the silo is its walls");
  for (const char* silo_only : {"outlet", "reinsertion", "sampling"})
    if (scene && stated(silo_only))
      throw ScenarioError(origin + ": key 'effects." + std::string(silo_only) + "' belongs to the silo protocol, not to an explicit scene");
  fx.outlet = !scene && stated("outlet").value_or(true);
  fx.reinsertion = !scene && stated("reinsertion").value_or(true);
  fx.sampling = !scene && stated("sampling").value_or(true);

  // What ran is what is written: neutral coefficients for the effects that are off.
  if (!fx.gravity) s.gravity = 0;
  for (ContactParams* p : contacts) {
    if (!fx.normal_damping) p->restitution = 1;
    if (!fx.friction) p->friction = 0;
  }
  if (!fx.polydispersity && !scene) s.grains.polydispersity = 0;
  if (!s.several_species()) {
    auto& one = s.species.front();
    one.material.contact = s.pair_contact.front() = s.contact, one.walls = s.walls, one.polydispersity = s.grains.polydispersity;
  } else {
    const std::size_t ns = s.species.size();
    for (std::size_t a = 0; a < ns; ++a) {
      s.species[a].material.contact = s.pair_contact[a * ns + a];
      if (!fx.polydispersity) s.species[a].polydispersity = 0;
    }
  }
  r["gravity"] = s.gravity;
  r["contact"]["restitution"] = s.contact.restitution, r["walls"]["restitution"] = s.walls.restitution;
  r["contact"]["friction"] = s.contact.friction, r["walls"]["friction"] = s.walls.friction;
  if (!scene) r["grains"]["polydispersity"] = s.grains.polydispersity;
  r["effects"] = effects_json(fx);
  if (scene) {
    auto& e = r["effects"];
    e.erase("outlet"), e.erase("reinsertion"), e.erase("sampling");
  }
  // After the resolved scenario's section, which has no keys for these (summary.json lists them).
  fx.species = s.several_species() && s.species_materials_differ();
  for (const ContactParams* p : contacts) {
    fx.hertz = fx.hertz || p->normal != NormalModel::linear;
    fx.adhesion = fx.adhesion || (p->normal == NormalModel::dmt && p->surface_energy > 0);
    fx.tangential_spring = fx.tangential_spring || (fx.friction && p->tangential != TangentialModel::dashpot);
    fx.rolling_resistance = fx.rolling_resistance || p->rolling != RollingModel::none;
  }
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& origin, const std::vector<std::string>& overrides,
                        Solver solver) {
  json user = parse_json_text(text, origin);
  check_tree(user, "", origin);
  std::set<std::string> overridden;
  for (const auto& o : overrides) apply_override(user, o, overridden);

  // Both ways of giving a quantity at once is a contradiction, not a preference.
  auto given = [&](const std::string& p) { return user.contains(pointer_of(p)) && !user.at(pointer_of(p)).is_null(); };
  if (given("silo.outlet.center") && given("silo.outlet.gap_to_right_wall"))
    throw ScenarioError(origin + ": keys 'silo.outlet.center' (e) and 'silo.outlet.gap_to_right_wall' (s) are both given; "
                        "give exactly one, they are related by e = (W - D)/2 - s");
  if (given("silo.fill_height") && given("grains.count"))
    throw ScenarioError(origin + ": keys 'silo.fill_height' and 'grains.count' are both given; give one, the other follows");

  json r;  // resolved: defaults overlaid by the user's values
  for (const auto& k : schema()) r[pointer_of(k.path)] = k.default_value;
  for (const auto& k : schema())
    if (user.contains(pointer_of(k.path))) r[pointer_of(k.path)] = user.at(pointer_of(k.path));

  Scenario s;
  s.scene.given = given("scene.grains") || given("scene.walls") || given("scene.box.left") || given("scene.box.right") ||
                  given("scene.box.bottom") || given("scene.box.top");
  s.name = r["name"].get<std::string>();
  if (!s.name.empty()) {
    // The name becomes a folder name (results/<name>): one path segment, printable.
    const bool control = std::any_of(s.name.begin(), s.name.end(), [](unsigned char c) { return c < 0x20 || c == 0x7f; });
    require(s.name.find('/') == std::string::npos && s.name.find('\\') == std::string::npos && s.name != "." &&
                s.name != ".." && s.name.find("..") == std::string::npos && !control,
            origin, "name", "= " + json(s.name).dump() + " must be a plain name: it becomes a folder name, so no '/', '\\', '..' or control characters");
  }
  if (s.name.empty()) s.name = std::filesystem::path(origin).stem().string();
  r["name"] = s.name;

  s.silo.width = number_at(r, "silo.width");
  require(s.silo.width > 0 && s.silo.width <= kMaxSiloWidth, origin, "silo.width",
          "must be in (0, " + num(kMaxSiloWidth) + "] grain diameters, got " + num(s.silo.width));
  auto& out = s.silo.outlet;
  out.width = number_at(r, "silo.outlet.width");
  require(out.width > 0, origin, "silo.outlet.width", "must be > 0, got " + num(out.width));
  require(out.width <= s.silo.width, origin, "silo.outlet.width",
          "(" + num(out.width) + ") is wider than the silo (silo.width = " + num(s.silo.width) + ")");
  const double half_room = (s.silo.width - out.width) / 2;  // largest |e| that keeps the outlet on the base
  if (given("silo.outlet.gap_to_right_wall")) {
    out.gap_to_right_wall = number_at(r, "silo.outlet.gap_to_right_wall");
    require(out.gap_to_right_wall >= 0, origin, "silo.outlet.gap_to_right_wall",
            "must be >= 0 (s = 0: outlet flush with the right wall), got " + num(out.gap_to_right_wall));
    out.center = half_room - out.gap_to_right_wall;
    require(out.center >= -half_room, origin, "silo.outlet.gap_to_right_wall",
            "= " + num(out.gap_to_right_wall) + " puts the outlet beyond the left wall (largest s is W - D = " +
                num(2 * half_room) + ")");
  } else {
    out.center = given("silo.outlet.center") ? number_at(r, "silo.outlet.center") : 0.0;
    require(std::fabs(out.center) <= half_room, origin, "silo.outlet.center",
            "= " + num(out.center) + " puts the outlet outside the base: |e| + D/2 must be <= W/2, so |e| <= " +
                num(half_room));
    out.gap_to_right_wall = half_room - out.center;
  }
  r["silo"]["outlet"]["center"] = out.center;
  r["silo"]["outlet"]["gap_to_right_wall"] = out.gap_to_right_wall;
  if (given("silo.hopper.angle")) {
    const double degrees = number_at(r, "silo.hopper.angle");
    require(degrees > 0 && degrees <= 90, origin, "silo.hopper.angle",
            "must be in (0, 90] degrees from the vertical (90: the flat base), got " + num(degrees));
    if (degrees < 90) s.silo.hopper_angle = degrees * std::numbers::pi / 180;
  }

  s.grains.diameter = number_at(r, "grains.diameter");
  require(s.grains.diameter > 0, origin, "grains.diameter", "must be > 0, got " + num(s.grains.diameter));
  s.grains.polydispersity = number_at(r, "grains.polydispersity");
  require(s.grains.polydispersity >= 0 && s.grains.polydispersity < 1, origin, "grains.polydispersity",
          "must be in [0, 1), got " + num(s.grains.polydispersity));
  s.grains.density = number_at(r, "grains.density");
  require(s.grains.density > 0, origin, "grains.density", "must be > 0, got " + num(s.grains.density));

  const std::string shape = r.at(pointer_of("grains.size_distribution")).get<std::string>();
  if (shape == "uniform_diameter") s.grains.size_distribution = SizeDistribution::UniformDiameter;
  else if (shape == "uniform_area") s.grains.size_distribution = SizeDistribution::UniformArea;
  else if (shape == "gaussian") s.grains.size_distribution = SizeDistribution::Gaussian;
  else
    throw ScenarioError(origin + ": key 'grains.size_distribution' must be uniform_diameter, uniform_area or gaussian, got '" +
                        shape + "'");
  parse_species_sizes(user, r, s, origin);
  const double mean_disc_area = s.mean_disc_area();
  const double hopper_area = silo_geometry(s).hopper_missing_area();  // 0 on a flat base: the same bits
  if (given("silo.fill_height")) {
    s.silo.fill_height = number_at(r, "silo.fill_height");
    require(s.silo.fill_height > 0, origin, "silo.fill_height", "must be > 0, got " + num(s.silo.fill_height));
    // (The flat silo's expressions as they were: the same bits, so the same fingerprints.)
    const double count = std::round(hopper_area == 0 ? kSettledSolidFraction * s.silo.width * s.silo.fill_height / mean_disc_area
                                                     : kSettledSolidFraction * (s.silo.width * s.silo.fill_height - hopper_area) / mean_disc_area);
    require(count >= 1, origin, "silo.fill_height", "is too low to hold a single grain");
    require(count <= kMaxGrains, origin, "silo.fill_height", "holds " + num(count) + " grains; at most 1e9 are allowed");
    s.grains.count = static_cast<int>(count);
  } else {
    const double count = number_at(r, "grains.count");
    require(count >= 1 && count <= kMaxGrains, origin, "grains.count", "must be in [1, 1e9], got " + num(count));
    s.grains.count = static_cast<int>(count);
    s.silo.fill_height = hopper_area == 0 ? s.grains.count * mean_disc_area / (kSettledSolidFraction * s.silo.width)
                                          : (s.grains.count * mean_disc_area / kSettledSolidFraction + hopper_area) / s.silo.width;
  }
  r["grains"]["count"] = s.grains.count;
  r["silo"]["fill_height"] = s.silo.fill_height;

  // The grains' law first: the walls' defaults are its resolved values (k_n from a Young's modulus).
  s.contact = contact_from(r, "contact", &s.contact);  // never null: Kind::Number
  validate_contact(s.contact, "contact", origin);
  parse_material(user, r, "contact", s.contact, origin, solver);
  s.walls = contact_from(r, "walls", &s.contact);
  validate_contact(s.walls, "walls", origin);
  parse_material(user, r, "walls", s.walls, origin, solver);
  r["walls"]["stiffness"] = s.walls.stiffness, r["walls"]["restitution"] = s.walls.restitution;
  r["walls"]["friction"] = s.walls.friction, r["walls"]["tangential_damping_ratio"] = s.walls.tangential_damping_ratio;
  parse_species_materials(user, r, s, origin, solver);

  s.gravity = number_at(r, "gravity");
  require(s.gravity >= 0, origin, "gravity", "must be >= 0 (it points down, -y), got " + num(s.gravity));

  for (auto [key, field] : {std::pair{"rigid.velocity_iterations", &s.rigid.velocity_iterations},
                             std::pair{"rigid.position_iterations", &s.rigid.position_iterations}}) {
    const double v = number_at(r, key);
    require(v >= 1 && v <= 1000, origin, key, "must be an integer in [1, 1000], got " + num(v));
    *field = static_cast<int>(v);
  }
  s.rigid.restitution_threshold = number_at(r, "rigid.restitution_threshold");
  require(s.rigid.restitution_threshold >= 0, origin, "rigid.restitution_threshold",
          "must be >= 0 (a speed), got " + num(s.rigid.restitution_threshold));

  s.time.dt = number_at(r, "time.dt");
  require(s.time.dt > 0, origin, "time.dt", "must be > 0, got " + num(s.time.dt));
  s.time.transient = number_at(r, "time.transient");
  require(s.time.transient >= 0, origin, "time.transient", "must be >= 0, got " + num(s.time.transient));
  s.time.duration = number_at(r, "time.duration");
  require(s.time.duration >= 0, origin, "time.duration", "must be >= 0, got " + num(s.time.duration));
  const double sample_every = number_at(r, "time.sample_every");
  require(sample_every >= 1 && sample_every <= 1e9, origin, "time.sample_every", "must be an integer >= 1, got " + num(sample_every));
  s.time.sample_every = static_cast<int>(sample_every);

  s.filling.max_settle_time = number_at(r, "filling.max_settle_time");
  require(s.filling.max_settle_time >= 0, origin, "filling.max_settle_time", "must be >= 0");
  s.filling.settled_kinetic_energy = number_at(r, "filling.settled_kinetic_energy");
  require(s.filling.settled_kinetic_energy >= 0, origin, "filling.settled_kinetic_energy", "must be >= 0");

  s.time.jam_after = number_at(r, "time.jam_after");
  require(s.time.jam_after > 0, origin, "time.jam_after", "must be > 0, got " + num(s.time.jam_after));
  const double avalanches = number_at(r, "clogging.avalanches");
  require(avalanches >= 0 && avalanches <= 1e6, origin, "clogging.avalanches", "must be in [0, 1e6] (0: off), got " + num(avalanches));
  s.clogging.avalanches = static_cast<int>(avalanches);
  for (const auto& [key, field] : {std::pair{"clogging.detect_time", &Scenario::Clogging::detect_time},
                                   {"clogging.rest_speed", &Scenario::Clogging::rest_speed},
                                   {"clogging.max_time", &Scenario::Clogging::max_time},
                                   {"clogging.pulse.speed", &Scenario::Clogging::pulse_speed}}) {
    s.clogging.*field = number_at(r, key);
    require(s.clogging.*field > 0, origin, key, "must be > 0, got " + num(s.clogging.*field));
  }
  s.clogging.pulse_height = 3 * s.silo.outlet.width;
  if (given("clogging.pulse.height")) {
    s.clogging.pulse_height = number_at(r, "clogging.pulse.height");
    require(s.clogging.pulse_height > 0, origin, "clogging.pulse.height", "must be > 0, got " + num(s.clogging.pulse_height));
  }
  // Every time is a whole number of steps: at most kMaxSteps of them, which no run reaches and
  // which a step counter holds exactly.
  for (const auto& [key, time] : {std::pair{"time.transient", s.time.transient}, {"time.duration", s.time.duration},
                                  {"time.jam_after", s.time.jam_after}, {"filling.max_settle_time", s.filling.max_settle_time},
                                  {"clogging.max_time", s.clogging.max_time}})
    require(time / s.time.dt <= kMaxSteps, origin, key,
            "= " + num(time) + " is " + num(time / s.time.dt) + " steps of time.dt = " + num(s.time.dt) + "; at most " +
                num(kMaxSteps) + " steps are allowed");
  s.filling.lattice_spacing = number_at(r, "filling.lattice_spacing");
  require(s.filling.lattice_spacing >= 0.7 && s.filling.lattice_spacing <= 3, origin, "filling.lattice_spacing",
          "must be in [0.7, 3] (below 1 the discs overlap by up to 1 - spacing of a diameter), got " +
              num(s.filling.lattice_spacing));
  const std::string method = r.at(pointer_of("filling.method")).get<std::string>();
  require(method == "lattice" || method == "poured", origin, "filling.method", "must be lattice or poured, got '" + method + "'");
  s.filling.poured = method == "poured";
  s.filling.relax_speed = number_at(r, "filling.relax_speed");
  require(s.filling.relax_speed > 0, origin, "filling.relax_speed", "must be > 0, got " + num(s.filling.relax_speed));
  require(s.silo.width >= s.filling.lattice_spacing * s.largest_diameter(), origin,
          "silo.width", "(" + num(s.silo.width) + ") is narrower than one grain of the filling");

  s.silo.base_grain_diameter = number_at(r, "silo.base.grain_diameter");
  require(s.silo.base_grain_diameter >= 0 && s.silo.base_grain_diameter <= half_room, origin, "silo.base.grain_diameter",
          "must be in [0, (W - D)/2 = " + num(half_room) + "] (0: a flat base), got " + num(s.silo.base_grain_diameter));

  const json& obstacles = r.at(pointer_of("silo.obstacles"));
  for (std::size_t k = 0; !obstacles.is_null() && k < obstacles.size(); ++k) {
    const std::string at = "silo.obstacles[" + std::to_string(k) + "]";
    const json& e = obstacles[k];
    SiloGeometry::Obstacle o;
    std::string half = "diameter/2";
    if (e.contains("from")) {  // a plate
      o.a = {e["from"][0].get<double>(), e["from"][1].get<double>()};
      o.b = {e["to"][0].get<double>(), e["to"][1].get<double>()};
      o.radius = e.value("thickness", 0.0) / 2;
      half = "thickness/2";
      require(o.radius >= 0, origin, at + ".thickness", "must be >= 0, got " + num(2 * o.radius));
      require(!o.is_disc(), origin, at, "has zero length (from and to are the same point): a disc is {x, y, diameter}");
    } else {
      o.a = o.b = {e["x"].get<double>(), e["y"].get<double>()};
      o.radius = e["diameter"].get<double>() / 2;
      require(o.radius > 0, origin, at + ".diameter", "must be > 0, got " + num(2 * o.radius));
    }
    for (const Vec2& p : {o.a, o.b}) {
      require(std::fabs(p.x) + o.radius < s.silo.width / 2, origin, at, "reaches the side walls (|x| + " + half +
              " must be < W/2 = " + num(s.silo.width / 2) + ")");
      require(p.y - o.radius > 0, origin, at, "reaches the base (y - " + half + " must be > 0)");
    }
    s.silo.obstacles.push_back(o);
  }

  if (s.silo.hopper_angle > 0) {
    const SiloGeometry g = silo_geometry(s);
    const double top = std::max(g.hopper_top_left(), g.hopper_top_right());
    require(s.silo.base_grain_diameter == 0, origin, "silo.base.grain_diameter",
            "must be 0 with a hopper (silo.hopper.angle): the hopper has no flat base to roughen");
    require(s.silo.fill_height > top + 2 * s.largest_diameter(), origin, "silo.hopper.angle",
            "= " + num(number_at(r, "silo.hopper.angle")) + " raises the hopper walls to y = " + num(top) +
                ", above the settled fill H = " + num(s.silo.fill_height) +
                " less two diameters (reinserted grains land on top): add grains or widen the angle");
    for (std::size_t k = 0; k < s.silo.obstacles.size(); ++k) {
      const auto& o = s.silo.obstacles[k];
      require(!g.outside_hopper(o.a.x, o.a.y, o.radius) && !g.outside_hopper(o.b.x, o.b.y, o.radius), origin,
              "silo.obstacles[" + std::to_string(k) + "]", "reaches a hopper wall (silo.hopper.angle)");
    }
  }

  s.reinsertion.below = number_at(r, "reinsertion.below");
  require(s.reinsertion.below > 0, origin, "reinsertion.below", "must be > 0 (h_e, a depth below the outlet), got " + num(s.reinsertion.below));

  s.sampling.bin_width = number_at(r, "sampling.bin_width");
  require(s.sampling.bin_width > 0 && s.sampling.bin_width <= s.silo.width, origin, "sampling.bin_width",
          "must be in (0, silo.width], got " + num(s.sampling.bin_width));
  s.sampling.profile_height = number_at(r, "sampling.profile_height");
  require(s.sampling.profile_height > -s.reinsertion.below, origin, "sampling.profile_height",
          "must lie above the reinsertion depth -reinsertion.below");
  s.sampling.field_top = number_at(r, "sampling.field_top");
  require(s.sampling.field_top >= 0 && s.sampling.field_top <= 1e5, origin, "sampling.field_top",
          "must be in [0, 1e5] (0: no field), got " + num(s.sampling.field_top));
  const std::string phi_kernel = r.at(pointer_of("sampling.phi_kernel")).get<std::string>();
  require(phi_kernel == "centre" || phi_kernel == "area", origin, "sampling.phi_kernel", "must be centre or area, got '" + phi_kernel + "'");
  s.sampling.phi_by_area = phi_kernel == "area";
  s.sampling.field_kernel = r.at(pointer_of("sampling.field_kernel")).get<std::string>();
  require(s.sampling.field_kernel == "heaviside" || s.sampling.field_kernel == "lucy", origin, "sampling.field_kernel",
          "must be heaviside or lucy, got '" + s.sampling.field_kernel + "'");

  const double members = number_at(r, "ensemble.members");
  require(members >= 1 && members <= 1e6, origin, "ensemble.members", "must be an integer >= 1, got " + num(members));
  s.ensemble.members = static_cast<int>(members);
  const json& seed = r.at(pointer_of("ensemble.seed"));
  require(!seed.is_number_integer() || seed.is_number_unsigned() || seed.get<long long>() >= 0, origin, "ensemble.seed",
          "must be >= 0, got " + seed.dump());
  s.ensemble.seed = seed.is_number_float() ? static_cast<std::uint64_t>(seed.get<double>()) : seed.get<std::uint64_t>();

  if (s.scene.given) {
    parse_scene(user, r, s, origin);
    for (const char* silo_only : {"silo", "filling", "reinsertion", "sampling", "clogging"}) r.erase(silo_only);
    r["grains"].erase("count"), r["grains"].erase("polydispersity"), r["grains"].erase("size_distribution");
    for (const char* k : {"transient", "sample_every", "jam_after"}) r["time"].erase(k);
    r.erase("ensemble");
  } else {
    r.erase("scene");
  }

  resolve_effects(user, r, s, origin);
  write_species(r, s);
  if (!s.scene.given) check_silo_makes_sense(s, origin);

  check_time_step_and_speeds(s, origin, solver);
  s.resolved = r;
  return s;
}

void refuse_repeated_keys(const std::vector<std::string>& overrides, const std::string& option) {
  std::set<std::string> seen;
  for (const auto& o : overrides) {
    const std::string key = o.substr(0, o.find('='));
    if (!seen.insert(key).second)
      throw ScenarioError(option + " " + o + ": key '" + key + "' is set twice; give each key once");
  }
}

SiloGeometry silo_geometry(const Scenario& s) {
  SiloGeometry g;
  g.width = s.silo.width;
  g.outlet_left = s.silo.outlet.center - s.silo.outlet.width / 2;
  g.outlet_right = s.silo.outlet.center + s.silo.outlet.width / 2;
  g.wall_top = std::max(1e4, 100 * s.silo.fill_height);
  g.base_grain_diameter = s.silo.base_grain_diameter;
  g.obstacles = s.silo.obstacles;
  g.hopper_angle = s.silo.hopper_angle;
  return g;
}

json effects_json(const Effects& e) {
  json j = {{"gravity", e.gravity}, {"normal_damping", e.normal_damping}, {"friction", e.friction},
            {"rotation", e.rotation}, {"polydispersity", e.polydispersity}, {"walls", e.walls},
            {"outlet", e.outlet}, {"reinsertion", e.reinsertion}, {"sampling", e.sampling}};
  for (const auto& [name, on] : {std::pair{"hertz", e.hertz}, std::pair{"adhesion", e.adhesion},
                                 std::pair{"tangential_spring", e.tangential_spring}, std::pair{"species", e.species},
                                 std::pair{"rolling_resistance", e.rolling_resistance},
                                 std::pair{"contact_history", e.contact_history()}})
    if (on) j[name] = true;
  return j;
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  return load_scenario(path, overrides, Solver::SoftContact);
}

std::string read_input_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st))
    throw ScenarioError(path + ": cannot open " + what + " (" + (ec ? ec.message() : std::string("No such file or directory")) + ")");
  if (std::filesystem::is_directory(st)) throw ScenarioError(path + ": cannot open " + what + " (it is a directory)");
  if (!std::filesystem::is_regular_file(st))
    throw ScenarioError(path + ": cannot open " + what + " (not a regular file: a FIFO, socket or device is not read)");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open " + what + " (" + std::strerror(errno ? errno : EACCES) + ")");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": cannot read " + what + " (" + std::strerror(errno ? errno : EIO) + ")");
  return buf.str();
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides, Solver solver) {
  return parse_scenario(read_input_file(path, "scenario file"), path, overrides, solver);
}

}  // namespace silo
