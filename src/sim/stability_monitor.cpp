#include "src/sim/stability_monitor.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "src/core/csv_numbers.h"

namespace silo {
namespace {

std::string at(long step) { return "at step " + std::to_string(step) + ": "; }

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

StabilityMonitor::StabilityMonitor(double smallest_radius, double gravity)
    : max_overlap_(kMaxOverlapFraction * smallest_radius), gravity_(gravity) {}

void StabilityMonitor::check(Backend& backend, const SceneEvents* events, long step) {
  const GrainState& s = backend.state();
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.vx[i]) || !std::isfinite(s.vy[i]) ||
        !std::isfinite(s.omega[i]))
      throw InstabilityError(step, at(step) + "grain " + std::to_string(s.id[i]) +
                                       " has a non-finite position, velocity or spin: the integration diverged "
                                       "(reduce time.dt; silo validate prints the bounds)");

  if (events && events->lost > lost_seen_) {
    const GrainLoss& l = events->first_loss;
    throw InstabilityError(step, at(step) + "grain " + std::to_string(l.grain) + " passed through " + l.through +
                                     " (now at x = " + fmt(l.x) + ", y = " + fmt(l.y) +
                                     "): it moved too far in one step against the wall's stiffness (lower time.dt)");
  }

  const OverlapRecord deepest = backend.take_largest_overlap();
  last_deepest_ = deepest.overlap;
  if (!relaxing_ && deepest.overlap > max_overlap_)
    throw InstabilityError(step, at(step) + "grain " + std::to_string(deepest.grain) + " overlaps " +
                                     (deepest.partner < 0 ? std::string("a wall") : "grain " + std::to_string(deepest.partner)) +
                                     " by " + fmt(deepest.overlap) + ", more than " + fmt(kMaxOverlapFraction) +
                                     " of the smallest radius: the contacts are too soft for this scene, or dt too "
                                     "large (raise contact.stiffness or lower time.dt)");

  const double e = kinetic_energy(s) + gravitational_energy(s, gravity_) + backend.elastic_energy();
  if (have_reference_ && !relaxing_ && !was_relaxing_) {
    const double input = events ? events->energy_added - energy_added_ : 0.0;
    double mean_mass = 0;
    for (double m : s.mass) mean_mass += m;
    mean_mass /= static_cast<double>(std::max<std::size_t>(1, s.size()));
    const double tolerance =
        kEnergyGrowthPerGrain * static_cast<double>(s.size()) * mean_mass * gravity_ + kEnergyGrowthOfKinetic * kinetic_;
    const double gain = e - energy_ - input;
    if (gain > tolerance) {
      // Name the fastest grain: where an instability grows, it is usually the culprit.
      std::size_t fast = 0;
      double v2 = -1;
      for (std::size_t i = 0; i < s.size(); ++i)
        if (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] > v2) v2 = s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i], fast = i;
      throw InstabilityError(step, at(step) + "the mechanical energy grew by " + fmt(gain) +
                                       " since the last check with no input to explain it (tolerance " + fmt(tolerance) +
                                       "); fastest grain " + std::to_string(s.id[fast]) + " at speed " +
                                       fmt(std::sqrt(v2)) + ": the integration is unstable (lower time.dt)");
    }
  }
  was_relaxing_ = relaxing_;
  energy_ = e;
  kinetic_ = kinetic_energy(s);
  energy_added_ = events ? events->energy_added : 0.0;
  have_reference_ = true;
  lost_seen_ = events ? events->lost : 0;
  last_good_ = s;
  last_good_step_ = step;
}

std::string grains_csv(const GrainState& s) {
  std::ostringstream out;
  out.precision(17);
  out << "id,x,y,vx,vy,omega,radius,mass\n";
  for (std::size_t i = 0; i < s.size(); ++i)
    out << s.id[i] << ',' << s.x[i] << ',' << s.y[i] << ',' << s.vx[i] << ',' << s.vy[i] << ',' << s.omega[i] << ','
        << s.radius[i] << ',' << s.mass[i] << '\n';
  return out.str();
}

GrainState read_grains_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line) || line != "id,x,y,vx,vy,omega,radius,mass")
    throw std::runtime_error(path + ": not a grains file of silo bench; delete it to prepare the state again");
  GrainState g;
  while (std::getline(in, line)) {
    double v[8];
    if (!read_csv_numbers(line, v, 8)) throw std::runtime_error(path + ": unreadable line '" + line + "'");
    g.id.push_back(static_cast<std::uint32_t>(v[0]));
    g.x.push_back(v[1]), g.y.push_back(v[2]), g.vx.push_back(v[3]), g.vy.push_back(v[4]);
    g.omega.push_back(v[5]), g.radius.push_back(v[6]), g.mass.push_back(v[7]);
  }
  return g;
}

}  // namespace silo
