#include "src/analysis/conventions.h"

namespace silo {

const char* name_of(Conventions::WallRule r) { return r == Conventions::WallRule::up_to_1d ? "up_to_1d" : "nearer_than_1d"; }
const char* name_of(Conventions::BinVelocity v) {
  return v == Conventions::BinVelocity::snapshot_mean ? "snapshot_mean" : "pooled";
}
const char* name_of(Conventions::Weights w) {
  return w == Conventions::Weights::blocks ? "blocks" : w == Conventions::Weights::members ? "members" : "unweighted";
}

const char* name_of(Conventions::CornerBins c) { return c == Conventions::CornerBins::keep ? "keep" : "drop"; }
const char* name_of(Conventions::Phi0 p) { return p == Conventions::Phi0::centre ? "centre" : "peak"; }
const char* name_of(Conventions::Members m) { return m == Conventions::Members::all ? "all" : "steady"; }

nlohmann::json Conventions::to_json() const {
  return {{"wall_rule", name_of(wall_rule)},
          {"bin_velocity", name_of(bin_velocity)},
          {"weights", name_of(weights)},
          {"shrink_covariance", shrink_covariance},
          {"phi0_error", phi0_error},
          {"corner_bins", name_of(corner_bins)},
          {"phi0", name_of(phi0)},
          {"members", name_of(members)}};
}

std::string Conventions::describe() const {
  return std::string("s = 0 wall rule ") + name_of(wall_rule) + ", bin velocity " + name_of(bin_velocity) + ", weights " +
         name_of(weights) + (shrink_covariance ? ", covariance scaled by chi2/dof below 1 too" : ", covariance never shrunk") +
         (phi0_error ? ", phi0's error carried" : ", phi0 taken as exact") + ", corner bins " + name_of(corner_bins) +
         ", phi0 " + name_of(phi0) + ", members " + name_of(members);
}

std::vector<ConventionVariant> convention_variants() {
  std::vector<ConventionVariant> v;
  v.push_back({"default (the paper's reading)", Conventions{}, ""});
  Conventions c;
  c.wall_rule = Conventions::WallRule::nearer_than_1d;
  v.push_back({"s = 0: keep the bin 1 d from the wall", c, "s = 0 wall rule"});
  c = {};
  c.bin_velocity = Conventions::BinVelocity::pooled;
  v.push_back({"bin velocity: grain-samples pooled", c, ""});
  c = {};
  c.weights = Conventions::Weights::members;
  v.push_back({"weights: errors over members only", c, "fit weights"});
  c = {};
  c.weights = Conventions::Weights::unweighted;
  v.push_back({"unweighted fit", c, "fit weights"});
  c = {};
  c.shrink_covariance = true;
  v.push_back({"covariance shrunk when chi2/dof < 1", c, ""});
  c = {};
  c.phi0_error = false;
  v.push_back({"phi0 taken as exact", c, ""});
  c = {};
  c.corner_bins = Conventions::CornerBins::drop;
  v.push_back({"corner bins left out", c, "corner bins"});
  c = {};
  c.phi0 = Conventions::Phi0::peak;
  v.push_back({"phi0: the highest bin in the outlet", c, "phi0's definition"});
  c = {};
  c.members = Conventions::Members::steady;
  v.push_back({"members the stationarity test flags left out", c, ""});
  return v;
}

}  // namespace silo
