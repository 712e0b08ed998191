#include "src/verify/verification.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "contact/vec2.h"
#include "src/sim/explicit_scene.h"
#include "src/verify/impact_theory.h"

namespace silo {

namespace {

struct ImpactGeometry {
  Vec2 n, t;  // n: from the grain's centre to the closest point of the wall; t = z x n
  double v_n, r, m;
};

ImpactGeometry impact_geometry(const Scenario& base) {
  if (!base.scene.given || base.scene.grains.size() != 1 || base.scene.walls.empty())
    throw ScenarioError(base.name + ": the oblique impact needs an explicit scene with one grain and a wall");
  const SceneGrain& g0 = base.scene.grains[0];
  const SceneWall& w = base.scene.walls[0];
  const Vec2 a{w.x0, w.y0}, b{w.x1, w.y1}, p{g0.x, g0.y};
  const Vec2 ab = b - a;
  const double along = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
  ImpactGeometry geo;
  geo.n = (a + along * ab) - p;
  geo.n = (1 / std::sqrt(dot(geo.n, geo.n))) * geo.n;
  geo.t = perp(1, geo.n);
  geo.v_n = dot(Vec2{g0.vx, g0.vy}, geo.n);
  if (geo.v_n <= 0) throw ScenarioError(base.name + ": the grain must move towards the wall");
  geo.r = g0.diameter / 2;
  geo.m = disc_mass(base.grains.density, geo.r);
  return geo;
}

}  // namespace

std::string oblique_theory_csv(const Scenario& base, double max_slip, int points) {
  const ImpactGeometry geo = impact_geometry(base);
  std::ostringstream o;
  o.precision(10);
  o << "slip_in,vt_change,spin,sliding_theory\n";
  for (int k = 0; k <= points; ++k) {
    const double slip = max_slip * k / points, u0 = slip * geo.v_n;
    const TangentialImpact tan = tangential_impact(base.walls, geo.m, geo.v_n, u0, geo.m / 3);
    o << slip << ',' << tan.tangential_impulse / (geo.m * geo.v_n) << ','
      << (geo.r * base.scene.grains[0].omega + 2 * tan.tangential_impulse / geo.m) / geo.v_n << ','
      << (tan.slid_throughout ? 1 : 0) << '\n';
  }
  return o.str();
}

std::vector<ObliquePoint> oblique_impact_sweep(const Scenario& base, const std::string& backend,
                                               const std::vector<double>& angles_deg) {
  const ImpactGeometry geo = impact_geometry(base);
  const Vec2 n = geo.n, t = geo.t;
  const double v_n = geo.v_n, r = geo.r, m = geo.m;
  const NormalImpact normal = normal_impact(base.walls, m, v_n);

  std::vector<ObliquePoint> out;
  for (double angle : angles_deg) {
    ObliquePoint pt;
    pt.angle_deg = angle;
    const double v_t = v_n * std::tan(angle * std::numbers::pi / 180);
    Scenario s = base;
    SceneGrain& g = s.scene.grains[0];
    const Vec2 v = v_n * n + v_t * t;
    g.vx = v.x, g.vy = v.y;
    const SceneResult res = run_explicit_scene(s, backend, {});
    const GrainState& st = res.final_state;
    const Vec2 v_out{st.vx[0], st.vy[0]};
    pt.vt_dem = dot(v_out, t) / v_n;
    pt.vn_dem = -dot(v_out, n) / v_n;
    pt.spin_dem = r * st.omega[0] / v_n;

    const double u0 = v_t + r * g.omega;
    const TangentialImpact tan = tangential_impact(base.walls, m, v_n, u0, m / 3);
    pt.slip_in = u0 / v_n;
    pt.vt_theory = (v_t + tan.tangential_impulse / m) / v_n;
    pt.spin_theory = r * (g.omega + 2 * tan.tangential_impulse / (m * r)) / v_n;
    pt.vn_theory = normal.restitution;
    pt.sliding = tan.slid_throughout;
    out.push_back(pt);
  }
  return out;
}

std::string oblique_csv(const std::vector<ObliquePoint>& points) {
  std::ostringstream o;
  o.precision(10);
  o << "angle_deg,slip_in,vt_dem,vt_theory,spin_dem,spin_theory,vn_dem,vn_theory,sliding_theory\n";
  for (const auto& p : points)
    o << p.angle_deg << ',' << p.slip_in << ',' << p.vt_dem << ',' << p.vt_theory << ',' << p.spin_dem << ','
      << p.spin_theory << ',' << p.vn_dem << ',' << p.vn_theory << ',' << (p.sliding ? 1 : 0) << '\n';
  return o.str();
}

}  // namespace silo
