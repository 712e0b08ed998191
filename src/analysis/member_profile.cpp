#include "src/analysis/member_profile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "src/core/number_text.h"
#include "src/sim/member_run.h"
#include "src/sim/results.h"
#include "src/sim/time_series.h"

namespace silo {
namespace {

namespace fs = std::filesystem;

struct Group {
  std::vector<double> vy, phi;
};

Group group_of(const ProfileSums& s, Conventions::BinVelocity reading, std::size_t bins) {
  Group g;
  for (std::size_t b = 0; b < bins && b < s.sum_vy.size(); ++b) {
    if (reading == Conventions::BinVelocity::snapshot_mean)
      g.vy.push_back(s.occupied[b] > 0 ? s.sum_mean_vy[b] / s.occupied[b] : NAN);
    else
      g.vy.push_back(s.count[b] > 0 ? s.sum_vy[b] / s.count[b] : NAN);
    g.phi.push_back(s.snapshots > 0 ? s.sum_phi[b] / static_cast<double>(s.snapshots) : NAN);
  }
  return g;
}


}  // namespace

void read_member_profile(const std::string& folder, ConfigResult& c, const Conventions& conv) {
  c.phi0 = centre_solid_fraction(c);
  c.errors = "profile.csv's standard errors";
  // Exactly the members profile.csv was made from (summary.json's per_member), whatever else
  // has finished since.
  std::vector<MemberResult> members;
  std::ifstream summary_file(fs::path(folder) / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  for (const auto& pm : summary.value("per_member", nlohmann::json::array())) {
    char name[32];
    std::snprintf(name, sizeof name, "member_%04d.json", pm.at("member").get<int>());
    // A sweep's configuration of an earlier one's scenario holds no members of its own.
    const fs::path members_dir = summary.contains("same_scenario_as")
                                     ? fs::path(folder).parent_path() / summary["same_scenario_as"].get<std::string>() / "members"
                                     : fs::path(folder) / "members";
    std::ifstream in(members_dir / name);
    if (!in) {
      members.clear();  // a member file missing: the profile.csv values and errors stand
      break;
    }
    const nlohmann::json j = nlohmann::json::parse(in);  // {fingerprint, result}
    members.push_back(member_result_from_json(j.contains("result") ? j.at("result") : j));
  }
  // A jammed member stopped flowing: its window is not the steady discharge the fits describe.
  for (const auto& pm : summary.value("per_member", nlohmann::json::array()))
    if (pm.value("jammed", false)) c.jammed.push_back(pm.at("member").get<int>());
  std::erase_if(members, [](const MemberResult& m) { return m.jammed; });
  if (!c.jammed.empty() && members.empty()) {
    c.all_jammed = !summary.value("per_member", nlohmann::json::array()).empty() &&
                   static_cast<std::size_t>(c.jammed.size()) == summary["per_member"].size();
    if (c.all_jammed) return;
  }
  if (members.empty()) {
    if (conv.bin_velocity == Conventions::BinVelocity::pooled)
      for (auto& r : c.profile) r.vy = r.vy_pooled, r.vy_stderr = r.vy_pooled_stderr;
    return;
  }
  const std::size_t bins = c.profile.size();
  // The groups the error is taken over.
  const bool by_blocks = conv.weights != Conventions::Weights::members || members.size() == 1;
  // Every member's stationarity is reported; Members::steady then leaves out the flagged ones
  // (all of them flagged: none is left out, there would be no profile).
  std::vector<bool> flagged(members.size(), false);
  for (std::size_t k = 0; k < members.size(); ++k) {
    const MemberResult& m = members[k];
    if (m.series_centre_vy.size() <= 8) continue;
    const double point_time = m.total().duration / static_cast<double>(m.series_centre_vy.size());
    c.stationarity.push_back(member_stationarity(m.member, m.transient_centre_vy, m.transient_discharged,
                                                 static_cast<double>(m.transient_series_every) * c.dt, m.series_centre_vy,
                                                 m.series_discharged, point_time));
    flagged[k] = !c.stationarity.back().stationary;
  }
  if (conv.members == Conventions::Members::steady && std::count(flagged.begin(), flagged.end(), false) > 0) {
    std::vector<MemberResult> kept;
    for (std::size_t k = 0; k < members.size(); ++k)
      if (!flagged[k]) kept.push_back(std::move(members[k]));
    members = std::move(kept);
  }
  std::vector<Group> groups;
  for (const auto& m : members) {
    if (by_blocks)
      for (const auto& b : m.blocks) {
        if (b.duration > 0) groups.push_back(group_of(b, conv.bin_velocity, bins));
      }
    else
      groups.push_back(group_of(m.total(), conv.bin_velocity, bins));
  }
  // The same error model as profile.csv's (block_errors in src/sim/results.h).
  const BlockErrors be = block_errors(members);
  const double tau = be.tau;
  const bool with_series = std::isfinite(be.tau);
  if (groups.size() < 2) {
    // One member left: its own value, without an error from a single group.
    if (members.size() == 1 && members.size() != flagged.size()) {
      const Group g = group_of(members[0].total(), conv.bin_velocity, bins);
      for (std::size_t b = 0; b < bins; ++b) c.profile[b].vy = g.vy[b], c.profile[b].phi = g.phi[b];
      c.phi0 = centre_solid_fraction(c);
    }
    return;
  }
  // Adjacent blocks of one member are correlated over about tau: var of the mean x (1 + 2 tau / T).
  double inflation = 1;
  if (by_blocks) {
    inflation = be.inflation;
    c.errors = std::to_string(members.size()) + " members x " + std::to_string(groups.size() / members.size()) +
               " time blocks of " + digits(be.block_time) + " time units" +
               (with_series ? ", autocorrelation time " + digits(tau) + " (errors x " + digits(inflation) + ")"
                            : ", no series: blocks taken as independent");
  } else {
    c.errors = std::to_string(members.size()) + " members";
  }
  c.tau = with_series ? tau : NAN;
  // The values are the members' mean, as in profile.csv; only the errors depend on the groups.
  std::vector<Group> totals;
  for (const auto& m : members) totals.push_back(group_of(m.total(), conv.bin_velocity, bins));
  for (std::size_t b = 0; b < bins; ++b) {
    std::vector<double> vy, phi, vy_mean, phi_mean;
    for (const auto& g : groups) vy.push_back(g.vy[b]), phi.push_back(g.phi[b]);
    for (const auto& g : totals) vy_mean.push_back(g.vy[b]), phi_mean.push_back(g.phi[b]);
    c.profile[b].vy = mean_and_error(vy_mean).mean, c.profile[b].vy_stderr = mean_and_error(vy).stderr_ * inflation;
    c.profile[b].phi = mean_and_error(phi_mean).mean, c.profile[b].phi_stderr = mean_and_error(phi).stderr_ * inflation;
  }
  // phi0 and its error from the same groups.
  const auto w = centre_weights(c);
  std::vector<double> phi0;
  for (const auto& g : groups) {
    double x = 0;
    for (const auto& [b, wb] : w) x += wb * g.phi[b];
    phi0.push_back(w.empty() ? NAN : x);
  }
  c.phi0 = centre_solid_fraction(c);
  c.phi0_stderr = mean_and_error(phi0).stderr_ * inflation;
}

}  // namespace silo
