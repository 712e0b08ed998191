#include "src/verify/convergence.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <numbers>
#include <sstream>

#include "src/core/grain_state.h"
#include "src/core/random.h"
#include "src/core/time_step.h"
#include "src/sim/backends.h"

namespace silo {
namespace {

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

GrainState discs(const std::vector<std::array<double, 5>>& d) {  // x, y, vx, vy, radius
  GrainState s;
  s.reset(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    s.x[i] = d[i][0], s.y[i] = d[i][1], s.vx[i] = d[i][2], s.vy[i] = d[i][3], s.radius[i] = d[i][4];
    s.mass[i] = disc_mass(1, d[i][4]);
    s.id[i] = static_cast<std::uint32_t>(i);
  }
  return s;
}

// A loose lattice of `n` polydisperse grains (radii 0.45..0.55) in a closed 12-wide box,
// with random velocities: it falls, collides and packs.
GrainState packing(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::array<double, 5>> d;
  const int columns = 10;
  for (int k = 0; k < n; ++k) {
    const double x = -5.4 + 1.2 * (k % columns), y = 0.7 + 1.2 * (k / columns);
    d.push_back({x, y, rng.uniform(-1, 1), rng.uniform(-1, 1), 0.45 + 0.1 * rng.uniform()});
  }
  return discs(d);
}

const std::vector<WallSegment> kBox = {{{-6, 0}, {6, 0}}, {{-6, 0}, {-6, 60}}, {{6, 0}, {6, 60}}};

double energy(Backend& b) {
  const GrainState& s = b.state();
  double e = b.elastic_energy();
  for (std::size_t i = 0; i < s.size(); ++i)
    e += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + 0.25 * s.mass[i] * s.radius[i] * s.radius[i] * s.omega[i] * s.omega[i] +
         s.mass[i] * s.y[i];
  return e;
}

std::unique_ptr<Backend> backend(GrainState g, const ContactParams& law, double dt, double gravity,
                                 const std::vector<WallSegment>& walls) {
  return make_backend("native", std::move(g), BackendConfig{law, law, gravity, dt, Effects{}, {}}, walls, nullptr);
}

// Positions by id (the backend reorders grains).
std::vector<std::array<double, 2>> by_id(const GrainState& s) {
  std::vector<std::array<double, 2>> p(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) p[s.id[i]] = {s.x[i], s.y[i]};
  return p;
}

double rms_difference(const GrainState& a, const GrainState& b) {
  const auto pa = by_id(a), pb = by_id(b);
  double ss = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) ss += std::pow(pa[i][0] - pb[i][0], 2) + std::pow(pa[i][1] - pb[i][1], 2);
  return std::sqrt(ss / static_cast<double>(pa.size()));
}

double largest_difference(const GrainState& a, const GrainState& b) {
  const auto pa = by_id(a), pb = by_id(b);
  double worst = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, std::hypot(pa[i][0] - pb[i][0], pa[i][1] - pb[i][1]));
  return worst;
}

}  // namespace

nlohmann::json ConvergencePoint::to_json() const {
  return {{"metric", metric}, {"steps_per_contact", steps_per_contact}, {"dt", dt},
          {"error", error},   {"cpu_seconds", cpu_seconds},             {"steps", steps}};
}

std::vector<ConvergencePoint> convergence_study(const ConvergenceOptions& o) {
  std::vector<ConvergencePoint> out;
  const double r = 0.5, m = disc_mass(1, r);
  const double tc = time_step_bounds(o.law, o.law, m).contact_duration_pair;  // mean pair: m_e = m / 2
  ContactParams elastic = o.law;
  elastic.restitution = 1, elastic.friction = 0;
  for (double n : o.steps_per_contact) {
    const double dt = tc / n;
    {  // restitution of a head-on pair
      const double v = 1, t0 = cpu_now();
      auto b = backend(discs({{-r - 0.01, 0, v, 0, r}, {r + 0.01, 0, -v, 0, r}}), o.law, dt, 0, {});
      const long steps = std::lround(4 * tc / dt) + std::lround(0.02 / v / dt);
      b->advance(steps);
      const auto p = b->state();
      const std::size_t a = p.id[0] == 0 ? 0 : 1, c = 1 - a;
      const double e = (p.vx[c] - p.vx[a]) / (2 * v);
      out.push_back({"restitution", n, dt, std::fabs(e - o.law.restitution), cpu_now() - t0, steps});
    }
    {  // energy drift of an elastic packing
      const double t0 = cpu_now();
      auto b = backend(packing(o.grains, 7), elastic, dt, 1, kBox);
      const double e0 = energy(*b);
      double worst = 0;
      const long steps = std::lround(o.time / dt), chunk = std::max(1L, steps / 100);
      for (long k = 0; k < steps; k += chunk) {
        b->advance(chunk);
        worst = std::max(worst, std::fabs(energy(*b) - e0));
      }
      out.push_back({"energy drift", n, dt, worst / o.grains / (m * 1 * 1), cpu_now() - t0, steps});
    }
    {  // trajectory error against dt / 16
      const double t0 = cpu_now();
      auto b = backend(packing(o.grains, 7), o.law, dt, 1, kBox);
      const long steps = std::lround(0.25 * o.time / dt);
      b->advance(steps);
      const double cpu = cpu_now() - t0;
      auto fine = backend(packing(o.grains, 7), o.law, dt / 16, 1, kBox);
      fine->advance(16 * steps);
      out.push_back({"trajectory error", n, dt, rms_difference(b->state(), fine->state()), cpu, steps});
    }
  }
  {  // the error of one step, from a packing mid-flow, against 16 steps of dt / 16
    auto settling = backend(packing(o.grains, 7), o.law, tc / 80, 1, kBox);
    settling->advance(std::lround(1.5 / (tc / 80)));  // packed, still moving: contacts everywhere
    const GrainState mid = settling->state();
    for (double n : o.steps_per_contact) {
      const double dt = tc / n, t0 = cpu_now();
      auto coarse = backend(mid, o.law, dt, 1, kBox);
      coarse->advance(1);
      const double cpu = cpu_now() - t0;
      auto fine = backend(mid, o.law, dt / 16, 1, kBox);
      fine->advance(16);
      out.push_back({"step error", n, dt, largest_difference(coarse->state(), fine->state()), cpu, 1});
    }
  }
  {  // divergence of two copies at the scenario's steps per contact (15)
    const double dt = tc / 15, t0 = cpu_now();
    auto a = backend(packing(o.grains, 7), o.law, dt, 1, kBox);
    GrainState moved = packing(o.grains, 7);
    moved.x[0] += 1e-12;
    auto b = backend(moved, o.law, dt, 1, kBox);
    const long chunk = std::max(1L, std::lround(0.01 / dt));
    long steps = 0;
    double t = NAN;
    while (static_cast<double>(steps) * dt < 20) {
      a->advance(chunk), b->advance(chunk), steps += chunk;
      if (rms_difference(a->state(), b->state()) > 0.01) {
        t = static_cast<double>(steps) * dt;
        break;
      }
    }
    out.push_back({"divergence time", 15, dt, t, cpu_now() - t0, 2 * steps});
  }
  return out;
}

std::string convergence_markdown(const std::vector<ConvergencePoint>& points) {
  std::ostringstream md;
  md.precision(3);
  md << "| metric | steps per contact | dt | error | steps | CPU s |\n|---|---|---|---|---|---|\n";
  for (const auto& p : points)
    md << "| " << p.metric << " | " << p.steps_per_contact << " | " << p.dt << " | " << p.error << " | " << p.steps << " | "
       << p.cpu_seconds << " |\n";
  return md.str();
}

}  // namespace silo
