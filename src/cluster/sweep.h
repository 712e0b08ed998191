#pragma once
// A sweep: one base scenario run over outlet widths x eccentricities (given by e, or by s), one
// results folder per configuration in a predictable tree:
//     OUT/D10_e0/, OUT/D10_e13/, OUT/D9_s0/, ...   (each an ordinary silo run folder)
//     OUT/sweep.json                                (what ran: the sweep, every configuration)
//     OUT/settled/                                  (each member's settled silo, shared)
// The closed silo does not depend on the outlet, so each ensemble member settles once and every
// configuration opens its outlet in that state. Rerunning the sweep skips finished members.
//
// Sweep file (keys checked like a scenario's):
//   {"name": "...", "description": "...",
//    "base": "../paper/centric_D10.json",      relative to the sweep file
//    "set": ["ensemble.members=4", ...],        overrides for every configuration
//    "outlet_widths": [9, 10, 11, 12, 13, 14],
//    "e": [0, 13], "s": [0, 1, 12],             at least one of the two
//    "backend": "native"}
// or, instead of the top-level grid, "groups": [{"outlet_widths": ..., "e"/"s": ..., "set": [...]}],
// each group with overrides of its own after the sweep's (a group that keeps its 2D fields).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace silo {

struct SweepConfig {
  std::string folder;  // "D10_e0"
  double outlet_width = 10;
  char by = 'e';       // 'e': silo.outlet.center, 's': silo.outlet.gap_to_right_wall
  double value = 0;
  std::string scenario_text;  // the base scenario with this outlet
  std::vector<std::string> sets;  // the sweep's overrides, then its group's
  // The index of an earlier configuration with the same scenario (by its hash, name and
  // description aside; e.g. D14_e13 is D14_s0 in a silo 40 wide): it is run once, there, and
  // this folder shows the same results under its own name. -1: its own scenario.
  int same_as = -1;
};

struct Sweep {
  std::string file, name, description, base_file, backend = "native";
  std::string base_hash;  // of the base file's text: the same sweep from any checkout
  std::vector<std::string> sets;
  std::vector<SweepConfig> configs;
  nlohmann::json to_json() const;  // OUT/sweep.json
};

// Reads and checks the sweep and every configuration's scenario (bad input: ScenarioError
// naming the field, or the configuration and its scenario field).
Sweep load_sweep(const std::string& path);

}  // namespace silo
