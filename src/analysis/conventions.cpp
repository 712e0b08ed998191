#include "src/analysis/conventions.h"

namespace silo {

const char* name_of(Conventions::WallRule r) { return r == Conventions::WallRule::up_to_1d ? "up_to_1d" : "nearer_than_1d"; }
const char* name_of(Conventions::BinVelocity v) {
  return v == Conventions::BinVelocity::snapshot_mean ? "snapshot_mean" : "pooled";
}
const char* name_of(Conventions::Weights w) {
  return w == Conventions::Weights::blocks ? "blocks" : w == Conventions::Weights::members ? "members" : "unweighted";
}

nlohmann::json Conventions::to_json() const {
  return {{"wall_rule", name_of(wall_rule)},
          {"bin_velocity", name_of(bin_velocity)},
          {"weights", name_of(weights)},
          {"shrink_covariance", shrink_covariance},
          {"phi0_error", phi0_error}};
}

std::string Conventions::describe() const {
  return std::string("s = 0 wall rule ") + name_of(wall_rule) + ", bin velocity " + name_of(bin_velocity) + ", weights " +
         name_of(weights) + (shrink_covariance ? ", covariance scaled by chi2/dof below 1 too" : ", covariance never shrunk") +
         (phi0_error ? ", phi0's error carried" : ", phi0 taken as exact");
}

std::vector<std::pair<std::string, Conventions>> convention_variants() {
  std::vector<std::pair<std::string, Conventions>> v;
  v.emplace_back("default (the paper's reading)", Conventions{});
  Conventions c;
  c.wall_rule = Conventions::WallRule::nearer_than_1d;
  v.emplace_back("s = 0: keep the bin 1 d from the wall", c);
  c = {};
  c.bin_velocity = Conventions::BinVelocity::pooled;
  v.emplace_back("bin velocity: grain-samples pooled", c);
  c = {};
  c.weights = Conventions::Weights::members;
  v.emplace_back("weights: errors over members only", c);
  c = {};
  c.weights = Conventions::Weights::unweighted;
  v.emplace_back("unweighted fit", c);
  c = {};
  c.shrink_covariance = true;
  v.emplace_back("covariance shrunk when chi2/dof < 1", c);
  c = {};
  c.phi0_error = false;
  v.emplace_back("phi0 taken as exact", c);
  return v;
}

}  // namespace silo
