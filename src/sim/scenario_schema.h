#pragma once
// The scenario schema engine, shared by the parser (scenario.cpp) and the physical checks
// (scenario_checks.cpp): every key with its kind, default and help; key lookup with "did you
// mean"; type checks of the user's JSON. Internal to src/sim/.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/sim/scenario.h"

namespace silo::scenario_detail {

using nlohmann::json;

enum class Kind { Number, Integer, String, OptionalNumber, OptionalString, OptionalBool, GrainList, WallList, SpeciesList, PairList, ObstacleList };

struct Key {
  std::string path;
  Kind kind;
  json default_value;
  std::string help;
  // Keys added after studies were shipped leave the fingerprint alone at their default, so that
  // a finished member stays valid (fingerprint_form in scenario.h).
  bool fingerprinted_at_default = true;
  // The resolved value fingerprint_form leaves out, where it is not the default (a walls.* key
  // whose null default resolves to the contact's value): null, the default.
  json neutral = nullptr;
};

// Every key the parser accepts. Defaults are the paper's values (Bhateja & Jain 2021, Sec. II).
const std::vector<Key>& schema();
const Key* find_key(const std::string& path);   // null: not a key
bool is_object_prefix(const std::string& path);  // a section such as "silo.outlet"
std::string unknown_key_message(const std::string& path);  // with the nearest key's name
void check_type(const Key& key, const json& v, const std::string& origin);
// Walks the user's JSON: every leaf must be a known key of the right type.
void check_tree(const json& node, const std::string& prefix, const std::string& origin);
json::json_pointer pointer_of(const std::string& path);  // "silo.width" -> /silo/width
double number_at(const json& j, const std::string& path);
// Throws ScenarioError "origin: key 'path' why" unless ok.
void require(bool ok, const std::string& origin, const std::string& path, const std::string& why);
std::string num(double v);  // shortest readable form, for messages
// The contact sub-models beyond the paper's law of one section, "contact" or "walls" (a walls
// key left out takes the contact's resolved value), read into p, checked, and written back
// resolved into r (scenario_materials.cpp).
void parse_material(const json& user, json& r, const std::string& section, ContactParams& p, const std::string& origin,
                    Solver solver);
std::string type_name(const json& v);  // "number", "string", ...
// The paper's four coefficients of one contact in range, or a ScenarioError naming section.key.
void validate_contact(const ContactParams& p, const std::string& section, const std::string& origin);
// The material keys a species or a pair of species may give (grains.species, contact.pairs).
const std::vector<std::string>& species_material_fields();
// grains.species, in two parts (scenario_species.cpp): the species' sizes and fractions, before
// the grain count is known (the mean disc area sets it from silo.fill_height); then their counts
// and materials, after contact.* and walls.* are resolved. Without grains.species, one species
// from grains.* and contact.*.
void parse_species_sizes(const json& user, const json& r, Scenario& s, const std::string& origin);
void parse_species_materials(const json& user, json& r, Scenario& s, const std::string& origin, Solver solver);
// The species and their pairs written back resolved into r, after the effects have set what is off.
void write_species(json& r, const Scenario& s);

// The physical checks of a parsed scenario: the time step against the stability and accuracy
// bounds, the fastest grain's travel per step and its impact overlap (scenario_checks.cpp). Sets
// s.smallest_radius and s.largest_speed, and adds warnings.
void check_time_step_and_speeds(Scenario& s, const std::string& origin, Solver solver);

}  // namespace silo::scenario_detail
