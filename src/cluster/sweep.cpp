#include "src/cluster/sweep.h"
#include "src/sim/backends.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "src/core/backend.h"
#include "src/core/checkpoint.h"
#include "src/sim/scenario.h"
#include "version.h"

namespace silo {
namespace {

using nlohmann::json;

std::vector<double> numbers_at(const json& j, const std::string& key, const std::string& origin) {
  if (!j.contains(key)) return {};
  const json& a = j.at(key);
  if (!a.is_array() || a.empty()) throw ScenarioError(origin + ": key '" + key + "' must be a non-empty array of numbers");
  std::vector<double> v;
  for (const auto& x : a) {
    if (!x.is_number()) throw ScenarioError(origin + ": key '" + key + "' must hold numbers only, got " + x.dump());
    v.push_back(x.get<double>());
  }
  return v;
}

}  // namespace

json Sweep::to_json() const {
  json c = json::array();
  for (const auto& k : configs)
    c.push_back({{"folder", k.folder}, {"outlet_width", k.outlet_width}, {"by", std::string(1, k.by)}, {"value", k.value},
                 {"set", k.sets}});
  std::error_code ec;
  const std::string base_path = std::filesystem::weakly_canonical(base_file, ec).string();
  json same = json::object();  // not in "configurations": a folder's claim compares those
  for (const auto& k : configs)
    if (k.same_as >= 0) same[k.folder] = configs[static_cast<std::size_t>(k.same_as)].folder;
  return {{"sweep_file", file}, {"name", name},    {"description", description}, {"base", base_file}, {"base_path", base_path}, {"base_hash", base_hash},
          {"set", sets},        {"backend", backend}, {"program", "silo-dem"},     {"git", kGitDescribe},
          {"configurations", c}, {"same_scenario", same}};
}

Sweep load_sweep(const std::string& path) {
  const std::string text = read_input_file(path, "sweep file");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw ScenarioError(path + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw ScenarioError(path + ": a sweep file is a JSON object");
  static const std::set<std::string> keys = {"name", "description", "base", "set", "outlet_widths", "e", "s", "backend", "groups"};
  for (const auto& [k, v] : j.items())
    if (!keys.count(k))
      throw ScenarioError(path + ": unknown key '" + k +
                          "'; a sweep has name, description, base, set, outlet_widths, e, s, groups, backend");
  Sweep sw;
  sw.file = path;
  sw.name = j.value("name", std::filesystem::path(path).stem().string());
  sw.description = j.value("description", "");
  if (!j.contains("base") || !j["base"].is_string()) throw ScenarioError(path + ": key 'base' (the base scenario file) is required");
  sw.base_file = (std::filesystem::path(path).parent_path() / j["base"].get<std::string>()).lexically_normal().string();
  if (j.contains("set")) {
    if (!j["set"].is_array()) throw ScenarioError(path + ": key 'set' must be an array of \"key=value\" strings");
    for (const auto& s : j["set"]) {
      if (!s.is_string()) throw ScenarioError(path + ": key 'set' must hold \"key=value\" strings, got " + s.dump());
      sw.sets.push_back(s.get<std::string>());
    }
  }
  if (j.contains("backend")) {
    if (!j["backend"].is_string()) throw ScenarioError(path + ": key 'backend' must be a backend name");
    sw.backend = j["backend"].get<std::string>();
  }
  make_backend(sw.backend, GrainState{}, BackendConfig{}, {}, nullptr);  // names the choices if unknown
  // The grid: outlet_widths x (e, s) at the top level, or several such groups.
  struct Group {
    std::vector<double> widths, es, ss;
    std::vector<std::string> sets;
    std::string label;  // appended to the group's folder names: groups that differ in 'set' alone
  };
  std::vector<Group> groups;
  auto read_group = [&](const json& g, const std::string& where) {
    for (const auto& [k, v] : g.items())
      if (k != "outlet_widths" && k != "e" && k != "s" && k != "set" && k != "label")
        throw ScenarioError(path + ": " + where + "unknown key '" + k + "'; a group has outlet_widths, e, s, set, label");
    const std::string at = where.empty() ? path : path + ": " + where.substr(0, where.size() - 2);  // "f.json: groups[1]"
    Group gr{numbers_at(g, "outlet_widths", at), numbers_at(g, "e", at), numbers_at(g, "s", at), sw.sets, ""};
    if (g.contains("set")) {
      if (!g["set"].is_array()) throw ScenarioError(path + ": " + where + "key 'set' must be an array of \"key=value\" strings");
      for (const auto& s : g["set"]) {
        if (!s.is_string()) throw ScenarioError(path + ": " + where + "key 'set' must hold \"key=value\" strings, got " + s.dump());
        gr.sets.push_back(s.get<std::string>());
      }
    }
    if (g.contains("label")) {
      const bool plain = g["label"].is_string() && !g["label"].get<std::string>().empty() &&
                         g["label"].get<std::string>().find_first_not_of(
                             "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") == std::string::npos;
      if (!plain)
        throw ScenarioError(path + ": " + where + "key 'label' must be a plain name (letters, digits, '.', '_', '-'): it ends folder names, got " +
                            g["label"].dump());
      gr.label = g["label"].get<std::string>();
    }
    if (gr.widths.empty()) throw ScenarioError(path + ": " + where + "key 'outlet_widths' (D values) is required");
    // The grid sets the outlet: a "set" of its keys would be silently overridden.
    for (const auto& kv : gr.sets)
      for (const char* grid : {"silo.outlet.width", "silo.outlet.center", "silo.outlet.gap_to_right_wall"})
        if (kv.rfind(std::string(grid) + "=", 0) == 0)
          throw ScenarioError(path + ": " + where + "'set' has " + kv + ", but the sweep's grid sets " + grid +
                              " (outlet_widths, e, s): give it there instead");
    if (gr.es.empty() && gr.ss.empty())
      throw ScenarioError(path + ": " + where + "give the eccentricities as 'e' (from the base centre) or 's' (gap to the right wall), or both");
    groups.push_back(gr);
  };
  if (j.contains("groups")) {
    if (j.contains("outlet_widths") || j.contains("e") || j.contains("s"))
      throw ScenarioError(path + ": give either 'groups' or outlet_widths with e and s at the top level, not both");
    if (!j["groups"].is_array() || j["groups"].empty()) throw ScenarioError(path + ": key 'groups' must be a non-empty array");
    for (std::size_t k = 0; k < j["groups"].size(); ++k) {
      if (!j["groups"][k].is_object()) throw ScenarioError(path + ": groups[" + std::to_string(k) + "] must be an object");
      read_group(j["groups"][k], "groups[" + std::to_string(k) + "]: ");
    }
  } else {
    json top = json::object();
    for (const char* k : {"outlet_widths", "e", "s"})
      if (j.contains(k)) top[k] = j[k];
    read_group(top, "");
  }

  std::ostringstream buf;
  try {
    buf << read_input_file(sw.base_file, "base scenario");
  } catch (const ScenarioError& e) {
    throw ScenarioError(path + ": key 'base': " + e.what());
  }
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a(buf.str())));
  sw.base_hash = hash;
  json base;
  try {
    base = json::parse(buf.str());
  } catch (const json::parse_error& e) {
    throw ScenarioError(sw.base_file + ": not valid JSON: " + e.what());
  }
  std::set<std::string> seen;
  std::map<std::string, int> scenario_keys;  // the resolved scenario, name aside -> its first configuration
  for (const auto& g : groups)
    for (double D : g.widths)
      for (const auto& [by, values] : {std::pair{'e', g.es}, std::pair{'s', g.ss}})
        for (double v : values) {
          SweepConfig c;
          c.outlet_width = D, c.by = by, c.value = v, c.sets = g.sets;
          std::ostringstream folder;  // (not string +: g++ 12 warns falsely, -Wrestrict, on that chain)
          folder << 'D' << D << '_' << by << v << (g.label.empty() ? "" : "_") << g.label;
          c.folder = folder.str();
          if (!seen.insert(c.folder).second) continue;  // listed by two groups: run once
          json scenario = base;
          if (scenario.contains("silo") && scenario["silo"].contains("outlet")) {
            scenario["silo"]["outlet"].erase("center");
            scenario["silo"]["outlet"].erase("gap_to_right_wall");
          }
          scenario["silo"]["outlet"]["width"] = D;
          scenario["silo"]["outlet"][by == 'e' ? "center" : "gap_to_right_wall"] = v;
          if (!scenario.contains("name") || scenario["name"].get<std::string>().empty()) scenario["name"] = sw.name + "_" + c.folder;
          else scenario["name"] = scenario["name"].get<std::string>() + "_" + c.folder;
          c.scenario_text = scenario.dump(2) + "\n";
          std::string key;
          try {
            json f = fingerprint_form(parse_scenario(c.scenario_text, sw.base_file, c.sets, solver_of(sw.backend)).resolved);
            f.erase("name"), f.erase("description");
            key = f.dump();
          } catch (const ScenarioError& e) {
            throw ScenarioError(path + ": configuration " + c.folder + ": " + e.what());
          }
          if (const auto it = scenario_keys.find(key); it != scenario_keys.end()) c.same_as = it->second;
          else scenario_keys.emplace(key, static_cast<int>(sw.configs.size()));
          sw.configs.push_back(std::move(c));
        }
  return sw;
}

}  // namespace silo
