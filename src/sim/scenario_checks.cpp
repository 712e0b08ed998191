#include <algorithm>
#include <cmath>

#include "src/core/time_step.h"
#include "src/sim/filling.h"
#include "src/sim/scenario_schema.h"

namespace silo::scenario_detail {

void check_time_step_and_speeds(Scenario& s, const std::string& origin, Solver solver) {
  // The time step: refused at or above the stability bound, a warning above the accuracy bound
  // (src/core/time_step.h derives both).
  double r_min = s.smallest_diameter() / 2;
  double r_max = s.largest_diameter() / 2;
  if (s.scene.given) {
    r_min = 1e300, r_max = 0;
    for (const auto& g : s.scene.grains) r_min = std::min(r_min, g.diameter / 2), r_max = std::max(r_max, g.diameter / 2);
  }
  s.smallest_radius = r_min;
  // The fastest a grain can move in this scene: free fall from the top of the initial filling to
  // the reinsertion depth. It must move a small fraction of the smallest radius per step (no
  // tunnelling through the base), and its impact overlap sqrt(m / k) v should stay small.
  double top, v_max;
  if (s.scene.given) {
    // Explicit scene: the fastest initial grain falling from the highest grain to the lowest
    // wall point (or grain) of the scene.
    double y_hi = -1e300, y_lo = 1e300, v2 = 0;
    for (const auto& g : s.scene.grains) {
      y_hi = std::max(y_hi, g.y), y_lo = std::min(y_lo, g.y);
      v2 = std::max(v2, g.vx * g.vx + g.vy * g.vy + (g.omega * g.diameter / 2) * (g.omega * g.diameter / 2));
    }
    for (const auto& w : s.scene.walls) y_lo = std::min({y_lo, w.y0, w.y1});
    top = y_hi;
    v_max = std::sqrt(v2 + 2 * s.gravity * std::max(0.0, y_hi - y_lo));
  } else {
    top = initial_fill_top(s);
    v_max = std::sqrt(2 * s.gravity * (top + s.reinsertion.below));
  }
  s.largest_speed = v_max;
  if (solver == Solver::SoftContact) {
    // The laws beyond the paper's are bounded where the scene presses them hardest: impacts at
    // its largest speed, and the weight of every grain on one contact (a loose upper bound).
    const double grains = s.scene.given ? static_cast<double>(s.scene.grains.size()) : s.grains.count;
    const double heaviest = s.scene.given ? disc_mass(s.grains.density, r_max) : s.heaviest_grain_mass();
    const SceneReach reach{r_min, v_max, grains * heaviest * s.gravity};
    TimeStepBounds tb = time_step_bounds(s.contact, s.walls, s.scene.given ? disc_mass(s.grains.density, r_min) : s.lightest_grain_mass(), reach);
    // Several species: the tightest of every pair's bounds, each at the lighter species' lightest grain.
    const std::size_t ns = s.species.size();
    for (std::size_t a = 0; ns > 1 && a < ns; ++a)
      for (std::size_t b = 0; b < ns; ++b) {
        const auto& sa = s.species[a];
        const double lightest = std::min(disc_mass(sa.density, sa.smallest_diameter() / 2),
                                         disc_mass(s.species[b].density, s.species[b].smallest_diameter() / 2));
        const TimeStepBounds pb = time_step_bounds(s.pair_contact[a * ns + b], sa.walls, lightest, reach);
        if (pb.stability < tb.stability) tb.stability = pb.stability, tb.stability_limited_by = pb.stability_limited_by;
        tb.accuracy = std::min(tb.accuracy, pb.accuracy);
        tb.contact_duration_pair = std::min(tb.contact_duration_pair, pb.contact_duration_pair);
        tb.contact_duration_wall = std::min(tb.contact_duration_wall, pb.contact_duration_wall);
      }
    s.step_bounds = tb;
    require(s.time.dt < tb.stability, origin, "time.dt",
            "= " + num(s.time.dt) + " is at or above the stability bound " + num(tb.stability) + " set by the " +
                tb.stability_limited_by + " (velocity-Verlet diverges there, docs/USER_GUIDE.md, 'Time step'); use dt <= " +
                num(std::min(tb.accuracy, 0.9 * tb.stability)) + " (" + num(kMinStepsPerContact) +
                " steps per contact, and below the bound)");
    if (s.time.dt > tb.accuracy)
      s.warnings.push_back("time.dt = " + num(s.time.dt) + " resolves the shortest contact (t_c = " +
                           num(tb.shortest_contact()) + ") with " + num(tb.shortest_contact() / s.time.dt) +
                           " steps, fewer than " + num(kMinStepsPerContact) +
                           ": the restitution that comes out may be off by more than 1.5% (docs/USER_GUIDE.md, 'Time step'); "
                           "dt <= " + num(tb.accuracy) + " avoids this");
    else if (s.time.dt > 0.9 * tb.stability)
      s.warnings.push_back("time.dt = " + num(s.time.dt) + " is within 10% of the stability bound " + num(tb.stability) +
                           " (" + tb.stability_limited_by + "): a denser local packing than assumed may diverge");
  }

  if (solver == Solver::Rigid) {
    // A rigid solver has no contact time to resolve; what it must not do is step over a wall
    // (continuous collision is off) or past Box2D's per-step translation clamp of 2 length units.
    const double travel = std::min(r_min, kRigidMaxTranslation);
    require(v_max * s.time.dt < travel, origin, "time.dt",
            "= " + num(s.time.dt) + " lets the fastest grain (from y = " + num(top) + ") at v = " + num(v_max) +
                " move " + num(v_max * s.time.dt) + " per step; box2d_rigid allows less than " + num(travel) +
                " (the smallest radius, and Box2D's clamp of 2 per step): it could pass through a wall");
    return;
  }
  require(v_max * s.time.dt < kMaxStepTravel * r_min, origin, "time.dt",
          "= " + num(s.time.dt) + " lets the fastest grain (from y = " + num(top) +
              ") at v = " + num(v_max) + " move " + num(v_max * s.time.dt / r_min) +
              " smallest radii per step; at most " + num(kMaxStepTravel) + " is allowed (it could pass through a wall)");
  const double impact_overlap = v_max * std::sqrt(disc_mass(s.grains.density, r_min) / s.walls.stiffness);
  if (impact_overlap > kMaxOverlapFraction / 2 * r_min)
    s.warnings.push_back("a grain falling from the top of the filling at v = " + num(v_max) +
                         " would overlap a wall by " + num(impact_overlap / r_min) +
                         " of its radius on impact (walls.stiffness = " + num(s.walls.stiffness) +
                         " is soft for this height); the run stops if an overlap exceeds " +
                         num(kMaxOverlapFraction) + " of a radius");
}

}  // namespace silo::scenario_detail
