#pragma once
// Deterministic accuracy metrics of the soft-sphere step, each against its cost. Unlike the
// ensemble study (accuracy_study.h) they carry no sampling noise, so each converges cleanly:
//  - restitution: a head-on pair of mean grains at N steps per contact: |e_out - e_n|;
//  - energy drift: an elastic, frictionless packing in a closed box under gravity, largest
//    |E(t) - E(0)| over `time` per grain, in m g d;
//  - trajectory error: the same packing after `time`, rms position difference from dt / 16;
//  - step error: one step from the packing, packed and still moving, against 16 steps of dt / 16:
//    the largest position difference of any grain (the local error of the step);
//  - divergence: two copies, one grain moved by 1e-12 d, the time until their rms positions
//    differ by 0.01 d (the horizon beyond which trajectories are statistics only).
// Each point carries its cost in steps (and CPU seconds).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "contact/linear_spring_dashpot.h"

namespace silo {

struct ConvergencePoint {
  std::string metric;
  double steps_per_contact = 0, dt = 0;
  double error = 0;        // the metric's error (see above), or the divergence time
  double cpu_seconds = 0;
  long steps = 0;
  nlohmann::json to_json() const;
};

struct ConvergenceOptions {
  ContactParams law;                     // grain-grain and grain-wall
  std::vector<double> steps_per_contact = {5, 10, 15, 20, 40, 80};
  int grains = 120;                      // the packing
  double time = 2;                       // of the energy and trajectory runs
};

std::vector<ConvergencePoint> convergence_study(const ConvergenceOptions& o);
std::string convergence_markdown(const std::vector<ConvergencePoint>& points);

}  // namespace silo
