#pragma once
// Clogging below the jamming width: the pieces of the protocol a member runs when
// clogging.avalanches > 0 (src/sim/member_run.cpp), each a function of the state alone.
//  - a clog: no grain through the outlet for clogging.detect_time, and every grain near the
//    outlet (within D of its centre, below y = D) slower than clogging.rest_speed;
//  - its arch: the lowest chain of touching grains that bridges the outlet, from a grain leaning
//    on a wall left of the outlet's centre to one leaning on a wall right of it (the contact
//    network of one force evaluation);
//  - the unclog: an upward kick of clogging.pulse.speed to the grains over the outlet, up to
//    clogging.pulse.height (an "air pulse"), the grains leaning on its corners included (centres
//    within a diameter beyond them); nothing outside that region moves;
//  - an avalanche: the grains out between an unclog (or the opening) and the next clog.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/core/backend.h"
#include "src/core/grain_state.h"
#include "src/core/silo_geometry.h"

namespace silo {

struct Arch {
  std::vector<std::uint32_t> grains;  // ids, from the left anchor to the right one (empty: none found)
  double span = 0;                    // between the anchors' wall contacts, along x
  double apex = 0;                    // the highest centre of the chain, above y = 0
  std::vector<double> xyr;            // x, y, radius of each of its grains, in the same order
  bool found() const { return !grains.empty(); }
};

struct Avalanche {
  double start = 0;     // time after the outlet opened when it began (the opening, or an unclog)
  double duration = 0;  // from its start to its last grain out
  long grains = 0;      // grains out through the outlet
  int pulses = 1;       // unclogs it took to start it (0 for the first, which the opening starts)
  Arch arch;            // the arch of the clog that ended it
};

nlohmann::json to_json(const Avalanche& a);
Avalanche avalanche_from_json(const nlohmann::json& j);

// Whether every grain within D of the outlet's centre and below y = D moves slower than
// `rest_speed` (and there is at least one); where there is none (an arch held by an obstacle
// above an empty space over the outlet), whether every grain in the silo does.
bool at_rest_near_outlet(const GrainState& st, const SiloGeometry& g, double rest_speed);

// The lowest chain bridging the outlet in the contacts `contacts` (one force evaluation's, the
// backend's recorded list); chains run through grains below `height` only. Where no chain runs
// from side to side and an obstacle stands over the outlet, the clog's arch is the lowest chain on
// each side of it, from the base to the obstacle, joined (its span from corner to corner).
Arch find_arch(const GrainState& st, const std::vector<ContactRecord>& contacts, const SiloGeometry& g, double height);

// x, y, radius of the grains within 3 D of the outlet's centre and below y = 3 D: the picture of
// a clog around its arch.
std::vector<double> grains_near_outlet(const GrainState& st, const SiloGeometry& g);

// The unclog's region: a disc of radius r at (x, y) with its centre over the outlet or within its
// diameter beyond a corner, below `height`, and reaching above y = 0 (grains already out are
// left alone).
bool in_pulse_region(const SiloGeometry& g, double height, double x, double y, double r);
// Adds `speed` upward to every grain of the region; returns how many it kicked.
long apply_pulse(GrainState& st, const SiloGeometry& g, double height, double speed);

}  // namespace silo
