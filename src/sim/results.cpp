#include "src/sim/results.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>
#include <thread>

#include "src/sim/ensemble.h"
#include "src/sim/member_run.h"
#include "src/core/silo_geometry.h"
#include "src/sim/time_series.h"
#include "version.h"

namespace silo {
namespace {


// The groups the error is taken over: members, or the time blocks of a single member.
std::vector<ProfileSums> error_groups(const EnsembleResult& e) {
  std::vector<ProfileSums> groups;
  if (e.members.size() > 1) {
    for (const auto& m : e.members) groups.push_back(m.total());
  } else if (!e.members.empty()) {
    for (const auto& b : e.members.front().blocks)
      if (b.duration > 0) groups.push_back(b);
  }
  return groups;
}

}  // namespace

MeanAndError mean_and_error(const std::vector<double>& v) {
  double sum = 0;
  int k = 0;
  for (double x : v)
    if (std::isfinite(x)) sum += x, ++k;
  if (k == 0) return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  const double mean = sum / k;
  if (k == 1) return {mean, std::numeric_limits<double>::quiet_NaN()};
  double ss = 0;
  for (double x : v)
    if (std::isfinite(x)) ss += (x - mean) * (x - mean);
  return {mean, std::sqrt(ss / (k - 1) / k)};
}

BlockErrors block_errors(const std::vector<MemberResult>& members) {
  BlockErrors b;
  b.members = static_cast<int>(members.size());
  double tau = 0;
  int with_series = 0;
  for (const auto& m : members) {
    for (const auto& blk : m.blocks)
      if (blk.duration > 0) ++b.blocks, b.block_time += blk.duration;
    if (m.series_centre_vy.size() > 8) {
      // The series' points are series_every snapshots apart: in time units through the window.
      const double point_time = m.total().duration / static_cast<double>(m.series_centre_vy.size());
      tau += series_statistics(m.series_centre_vy).tau * point_time, ++with_series;
    }
  }
  if (b.blocks > 0) b.block_time /= b.blocks;
  if (with_series > 0 && b.block_time > 0) b.tau = tau / with_series, b.inflation = std::sqrt(1 + 2 * b.tau / b.block_time);
  return b;
}

namespace {
std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
}  // namespace

std::string BlockErrors::describe() const {
  return "standard error over " + std::to_string(members) + (members == 1 ? " member" : " members") + " x " +
         std::to_string(members > 0 ? blocks / members : 0) + " time blocks of " + shortest(block_time) + " time units" +
         (std::isfinite(tau) ? ", times " + shortest(inflation) + " for the outlet velocity's autocorrelation time " + shortest(tau)
                             : ", the blocks taken as independent (no series)");
}

std::string ErrorMethod::describe() const {
  std::string d = blocks.describe();
  if (!over_members) d += "; one member: run more for errors that also see the filling";
  return d;
}

ErrorMethod error_method(const EnsembleResult& e) {
  return {e.members.size() > 1, static_cast<int>(error_groups(e).size()), block_errors(e.members)};
}

std::vector<ProfileRow> ensemble_profile(const Scenario& s, const EnsembleResult& e) {
  const SiloGeometry g = silo_geometry(s);
  const OutletProfile profile(s, g);
  const auto groups = error_groups(e);
  std::vector<ProfileSums> blocks;
  for (const auto& m : e.members)
    for (const auto& blk : m.blocks)
      if (blk.duration > 0) blocks.push_back(blk);
  const double inflation = block_errors(e.members).inflation;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  struct Values {
    std::vector<double> vy, pooled, phi;
  };
  auto values_of = [](const std::vector<ProfileSums>& gs, std::size_t b) {
    Values v;
    for (const auto& grp : gs) {
      v.vy.push_back(grp.occupied[b] > 0 ? grp.sum_mean_vy[b] / grp.occupied[b] : nan);
      v.pooled.push_back(grp.count[b] > 0 ? grp.sum_vy[b] / grp.count[b] : nan);
      v.phi.push_back(grp.snapshots > 0 ? grp.sum_phi[b] / static_cast<double>(grp.snapshots) : nan);
    }
    return v;
  };
  std::vector<ProfileRow> rows;
  for (std::size_t b = 0; b < profile.bins().size(); ++b) {
    ProfileRow row;
    row.x = profile.bins()[b].x;
    row.xhat = 2 * (row.x - s.silo.outlet.center) / s.silo.outlet.width;
    for (const auto& grp : groups) row.samples += grp.count[b];
    // The values: the members' mean (a single member's blocks' mean); the errors: over the blocks.
    const Values m = values_of(groups, b), k = values_of(blocks, b);
    const auto v = mean_and_error(m.vy), q = mean_and_error(m.pooled), p = mean_and_error(m.phi);
    row.vy = v.mean, row.phi = p.mean, row.vy_pooled = q.mean;
    row.vy_stderr = mean_and_error(k.vy).stderr_ * inflation;
    row.phi_stderr = mean_and_error(k.phi).stderr_ * inflation;
    row.vy_pooled_stderr = mean_and_error(k.pooled).stderr_ * inflation;
    if (e.members.size() > 1) row.vy_member_stderr = v.stderr_, row.phi_member_stderr = p.stderr_;
    rows.push_back(row);
  }
  return rows;
}

MeanAndError discharge_rate(const EnsembleResult& e) {
  std::vector<double> rates;
  for (const auto& grp : error_groups(e)) rates.push_back(grp.duration > 0 ? grp.discharged / grp.duration : NAN);
  return mean_and_error(rates);
}

nlohmann::json time_series_summary(const Scenario& s, const EnsembleResult& e) {
  using nlohmann::json;
  // The interval between the series' points (a finished member's hold several snapshots each).
  const double every = e.members.empty() ? 1.0 : static_cast<double>(e.members.front().series_every);
  const double interval = s.time.sample_every * s.time.dt * every;
  json per_member = json::array();
  double tau = 0, var = 0, overhead = 0, sampling = 0;
  long snapshots = 0;
  int counted = 0;
  for (const auto& m : e.members) {
    if (m.series_discharged.size() < 2) continue;
    const SeriesStatistics q = series_statistics(m.series_discharged);
    per_member.push_back({{"member", m.member},
                          {"outlet_centre_vy", series_statistics(m.series_centre_vy).to_json(interval)},
                          {"discharged_per_point", q.to_json(interval)}});
    tau += q.tau, var += q.variance, snapshots += q.samples, ++counted;
    overhead += static_cast<double>(m.relax_steps + m.settle_steps + m.transient_steps);
    sampling += static_cast<double>(m.sampling_steps);
  }
  json out = {{"point_interval", interval}, {"snapshots_per_point", every}, {"per_member", per_member}};
  if (counted == 0) return out;
  tau /= counted, var /= counted, overhead /= counted;
  // The discharge rate's error against its cost (steps), two ways: these members, and one long
  // run of the same total sampling time (one settling and transient), from the measured
  // autocorrelation. stderr^2 x cost: lower buys more accuracy per CPU-hour.
  const double long_stderr = std::sqrt(2 * tau * var / static_cast<double>(snapshots)) / interval;
  const double long_cost = overhead + sampling;
  const double members_cost = counted * overhead + sampling;
  const auto rate = discharge_rate(e);
  out["accuracy_per_cost"] = {
      {"note", "discharge rate: standard error and cost in steps per grain; stderr^2 x steps is lower for the cheaper way to a given accuracy"},
      {"members", {{"stderr", std::isfinite(rate.stderr_) ? json(rate.stderr_) : json(nullptr)}, {"steps", members_cost},
                   {"stderr2_x_steps", std::isfinite(rate.stderr_) ? json(rate.stderr_ * rate.stderr_ * members_cost) : json(nullptr)}}},
      {"one_long_run_estimate", {{"stderr", long_stderr}, {"steps", long_cost}, {"stderr2_x_steps", long_stderr * long_stderr * long_cost},
                                 {"autocorrelation_time", tau * interval}}}};
  return out;
}

std::vector<std::string> run_warnings(const Scenario& s, const EnsembleResult& e) {
  std::vector<std::string> out = s.warnings;
  const long settle_max = std::llround(s.filling.max_settle_time / s.time.dt);
  for (const auto& m : e.members)
    if (!s.scene.given && m.settle_steps >= settle_max && m.settled_kinetic_energy >= s.filling.settled_kinetic_energy) {
      char w[320];
      std::snprintf(w, sizeof w,
                    "member %d: filling.max_settle_time = %g was reached before the grains settled (mean kinetic energy "
                    "%.3g per grain, above filling.settled_kinetic_energy = %g): the outlet opened on a moving packing",
                    m.member, s.filling.max_settle_time, m.settled_kinetic_energy, s.filling.settled_kinetic_energy);
      out.push_back(w);
    }
  return out;
}

nlohmann::json make_summary(const Scenario& s, const std::string& backend, const EnsembleResult& e, int threads) {
  using nlohmann::json;
  long steps = 0, reinserted = 0, lost = 0;
  int jammed = 0;
  double particle_steps = 0, cpu_seconds = 0;
  json members = json::array();
  for (const auto& m : e.members) {
    steps += m.total_steps();
    reinserted += m.reinserted;
    lost += m.lost;
    particle_steps += static_cast<double>(m.computed_steps()) * s.grains.count;  // not the shared settling
    cpu_seconds += m.wall_seconds;
    const ProfileSums t = m.total();
    members.push_back({{"member", m.member},
                       {"seed", m.seed},
                       {"relax_steps", m.relax_steps},
                       {"settle_steps", m.settle_steps},
                       {"settled_shared", m.settled_shared},
                       {"settle_time", static_cast<double>(m.settle_steps) * s.time.dt},
                       {"settled_kinetic_energy_per_grain", m.settled_kinetic_energy},
                       {"transient_steps", m.transient_steps},
                       {"sampling_steps", m.sampling_steps},
                       {"snapshots", t.snapshots},
                       {"discharged", t.discharged},
                       {"discharge_rate", t.duration > 0 ? t.discharged / t.duration : 0.0},
                       {"grains_reinserted", m.reinserted},
                       {"grains_lost", m.lost},
                       {"jammed", m.jammed},
                       {"drained", m.drained},
                       {"grains_removed", m.removed},
                       {"jam_time", m.jammed ? json(m.jam_time) : json(nullptr)},
                       {"wall_seconds", m.wall_seconds}});
    if (m.jammed) ++jammed;
  }
  const auto rate = discharge_rate(e);
  auto finite_or_null = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  const json series = time_series_summary(s, e);
  const double sampled_time = e.members.empty() ? 0 : static_cast<double>(e.members.front().sampling_steps) * s.time.dt;
  return {
      {"program", "silo-dem"},
      {"version", kVersion},
      {"git", kGitDescribe},
      {"backend", backend},
      {"effects", effects_json(s.effects)},
      {"scenario", s.resolved},
      {"seeds", {{"ensemble_seed", s.ensemble.seed}, {"member_seed", "splitmix64(splitmix64(ensemble_seed) ^ member)"}}},
      {"threads", threads},
      {"threads_per_member", threads_per_member(threads, s.ensemble.members)},
      {"machine_threads", std::thread::hardware_concurrency()},
      {"members", e.members.size()},
      {"steps", steps},
      {"simulated_time", static_cast<double>(steps) * s.time.dt},
      {"sampled_time_per_member", sampled_time},
      {"wall_seconds", e.wall_seconds},
      {"particle_steps_per_second", cpu_seconds > 0 ? particle_steps / cpu_seconds : 0.0},
      {"particle_steps_per_second_note", "per member: grain count x steps / wall seconds of each member, summed over members (each member on threads_per_member threads)"},
      {"discharge_rate", {{"value", finite_or_null(rate.mean)},
                          {"stderr", finite_or_null(rate.stderr_)},
                          {"unit", "grains per unit time sqrt(d/g), net through y = 0"}}},
      {"error_estimate", error_method(e).describe()},
      {"time_series", series},
      {"jammed", jammed > 0},
      {"jammed_members", jammed},
      {"jam_rule", "a member is jammed when no grain passes the open outlet for time.jam_after; it then ends, "
                   "and jam_time is when its last grain passed, after the outlet opened"},
      {"warnings", run_warnings(s, e)},
      {"members_reused", e.reused},
      {"members_resumed_from_checkpoint", e.resumed},
      {"grains_reinserted", reinserted},
      {"grains_lost", lost},
      {"per_member", members},
      {"clogging", clogging_summary(s, e)},
  };
}

std::string avalanches_csv(const Scenario& s, const EnsembleResult& e) {
  if (!s.clogging.on()) return "";
  std::ostringstream out;
  out.precision(10);
  out << "member,avalanche,start,duration,grains,pulses,arch_grains,arch_span,arch_apex\n";
  for (const auto& m : e.members)
    for (std::size_t k = 0; k < m.avalanches.size(); ++k) {
      const Avalanche& a = m.avalanches[k];
      out << m.member << ',' << k << ',' << a.start << ',' << a.duration << ',' << a.grains << ',' << a.pulses << ','
          << a.arch.grains.size() << ',' << a.arch.span << ',' << a.arch.apex << '\n';
    }
  return out.str();
}

nlohmann::json clogging_summary(const Scenario& s, const EnsembleResult& e) {
  if (!s.clogging.on()) return nullptr;
  std::vector<double> sizes, durations, arches;
  long censored = 0, arches_not_found = 0;
  for (const auto& m : e.members) {
    for (std::size_t k = 1; k < m.avalanches.size(); ++k) {
      sizes.push_back(static_cast<double>(m.avalanches[k].grains));
      durations.push_back(m.avalanches[k].duration);
    }
    for (const Avalanche& a : m.avalanches) {
      if (a.arch.found()) arches.push_back(static_cast<double>(a.arch.grains.size()));
      else ++arches_not_found;
    }
    censored += m.avalanche_censored >= 0;
  }
  auto stat = [](const std::vector<double>& v) {
    const MeanAndError m = mean_and_error(v);
    return nlohmann::json{{"value", std::isfinite(m.mean) ? nlohmann::json(m.mean) : nlohmann::json(nullptr)},
                          {"stderr", std::isfinite(m.stderr_) ? nlohmann::json(m.stderr_) : nlohmann::json(nullptr)}};
  };
  return {{"avalanches_counted", sizes.size()},
          {"mean_avalanche_grains", stat(sizes)},
          {"mean_avalanche_duration", stat(durations)},
          {"mean_arch_grains", stat(arches)},
          {"arches_not_found", arches_not_found},
          {"members_cut_by_max_time", censored},
          {"rule", "each member's first avalanche (it starts from the filling) is left out; errors: standard error "
                   "over the avalanches, taken as independent"}};
}

std::string profile_csv(const std::vector<ProfileRow>& rows) {
  std::ostringstream out;
  out.precision(10);
  out << "x,xhat,vy,vy_stderr,phi,phi_stderr,samples,vy_pooled,vy_pooled_stderr,vy_member_stderr,phi_member_stderr\n";
  auto v = [](double d) { return std::isfinite(d) ? (std::ostringstream() << std::setprecision(10) << d).str() : std::string("nan"); };
  for (const auto& r : rows)
    out << v(r.x) << ',' << v(r.xhat) << ',' << v(r.vy) << ',' << v(r.vy_stderr) << ',' << v(r.phi) << ','
        << v(r.phi_stderr) << ',' << static_cast<long long>(r.samples) << ',' << v(r.vy_pooled) << ','
        << v(r.vy_pooled_stderr) << ',' << v(r.vy_member_stderr) << ',' << v(r.phi_member_stderr) << '\n';
  return out.str();
}

}  // namespace silo

namespace silo {

std::string field_csv(const Scenario& s, const EnsembleResult& e) {
  const FieldGrid g = field_grid(s);
  if (g.size() == 0 || e.members.empty() || e.members.front().field.sum_w.size() != g.size()) return "";
  FieldSums total;
  total.resize(g.size());
  for (const auto& m : e.members) total.add(m.field);
  std::ostringstream out;
  out << std::setprecision(10);
  out << "x,y,vx,vy,speed,phi,vy_stderr,phi_stderr,weight\n";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const std::size_t b = static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.nx) + static_cast<std::size_t>(ix);
      const double w = total.sum_w[b];
      const double vx = w > 0 ? total.sum_wvx[b] / w : nan, vy = w > 0 ? total.sum_wvy[b] / w : nan;
      const double phi = total.snapshots > 0 ? total.sum_phi[b] / static_cast<double>(total.snapshots) : nan;
      std::vector<double> vys, phis;  // per member, for the standard error
      for (const auto& m : e.members) {
        vys.push_back(m.field.sum_w[b] > 0 ? m.field.sum_wvy[b] / m.field.sum_w[b] : nan);
        phis.push_back(m.field.snapshots > 0 ? m.field.sum_phi[b] / static_cast<double>(m.field.snapshots) : nan);
      }
      out << g.x(ix) << ',' << g.y(iy) << ',' << vx << ',' << vy << ',' << std::hypot(vx, vy) << ',' << phi << ','
          << mean_and_error(vys).stderr_ << ',' << mean_and_error(phis).stderr_ << ',' << w << '\n';
    }
  return out.str();
}

}  // namespace silo
