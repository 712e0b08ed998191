#include "src/sim/explicit_scene.h"
#include "src/sim/backends.h"

#include <chrono>
#include <cmath>

#include "src/core/backend.h"
#include "src/core/silo_geometry.h"
#include "src/sim/stability_monitor.h"
#include "src/sim/trajectory.h"
#include "version.h"

namespace silo {
namespace {

double total_energy(Backend& b, double g) {
  return kinetic_energy(b.state()) + gravitational_energy(b.state(), g) + b.elastic_energy();
}

}  // namespace

GrainState scene_grains(const Scenario& s) {
  GrainState st;
  st.reset(s.scene.grains.size());
  for (std::size_t i = 0; i < s.scene.grains.size(); ++i) {
    const SceneGrain& g = s.scene.grains[i];
    st.x[i] = g.x, st.y[i] = g.y, st.vx[i] = g.vx, st.vy[i] = g.vy, st.omega[i] = g.omega;
    st.radius[i] = g.diameter / 2;
    st.mass[i] = disc_mass(s.grains.density, st.radius[i]);
    st.id[i] = g.id;
  }
  return st;
}

SceneResult run_explicit_scene(const Scenario& s, const std::string& backend_name, const TrajectoryOptions& trajectory) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<WallSegment> walls;
  for (const auto& w : s.scene.walls) walls.push_back({{w.x0, w.y0}, {w.x1, w.y1}});
  const BackendConfig cfg{s.contact, s.walls, s.gravity, s.time.dt, s.effects, s.rigid};
  std::unique_ptr<Backend> b = make_backend(backend_name, scene_grains(s), cfg, walls, nullptr);

  StabilityMonitor monitor(s.smallest_radius, s.gravity);
  SceneResult res;
  res.energy_initial = total_energy(*b, s.gravity);

  std::unique_ptr<TrajectoryWriter> writer;
  if (!trajectory.path.empty()) {
    writer = std::make_unique<TrajectoryWriter>(trajectory.path);
    b->set_contact_recording(true);
    b->state_changed();  // the same forces as at construction, now recorded
    writer->record(0, b->state(), b->recorded_contacts());
    b->set_contact_recording(false);
  }
  monitor.check(*b, nullptr, 0);

  const long total = std::lround(s.time.duration / s.time.dt);
  const long block = writer ? trajectory.every : 1000;
  for (long done = 0; done < total;) {
    const long k = std::min(block, total - done);
    if (writer) {
      if (k > 1) b->advance(k - 1);
      b->set_contact_recording(true);
      b->advance(1);
      b->set_contact_recording(false);
    } else {
      b->advance(k);
    }
    done += k;
    if (writer) writer->record(static_cast<double>(done) * s.time.dt, b->state(), b->recorded_contacts());
    monitor.check(*b, nullptr, done);
  }
  if (writer) writer->finish();
  res.steps = total;
  res.energy_final = total_energy(*b, s.gravity);
  res.final_state = b->state();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

nlohmann::json scene_summary(const Scenario& s, const std::string& backend, const SceneResult& r,
                             const TrajectoryOptions& trajectory) {
  using nlohmann::json;
  json grains = json::array();
  const GrainState& st = r.final_state;
  for (std::size_t i = 0; i < st.size(); ++i)
    grains.push_back({{"id", st.id[i]}, {"x", st.x[i]}, {"y", st.y[i]}, {"vx", st.vx[i]}, {"vy", st.vy[i]}, {"omega", st.omega[i]}});
  return {{"program", "silo-dem"},
          {"version", kVersion},
          {"git", kGitDescribe},
          {"backend", backend},
          {"scenario", s.resolved},
          {"kind", "explicit scene"},
          {"effects", s.resolved.at("effects")},
          {"steps", r.steps},
          {"simulated_time", static_cast<double>(r.steps) * s.time.dt},
          {"wall_seconds", r.wall_seconds},
          {"energy", {{"initial", r.energy_initial},
                      {"final", r.energy_final},
                      {"change", r.energy_final - r.energy_initial},
                      {"note", "kinetic + rotational + gravitational (m g y) + elastic (k delta^2 / 2; Hertz 2/5 k sqrt(R_e) delta^(5/2), and the tangential and rolling springs)"}}},
          {"trajectory", trajectory.path.empty() ? json(nullptr)
                                                 : json{{"grains", trajectory.path},
                                                        {"contacts", TrajectoryWriter::contacts_path(trajectory.path)},
                                                        {"every", trajectory.every}}},
          {"warnings", s.warnings},
          {"final_grains", grains}};
}

}  // namespace silo
