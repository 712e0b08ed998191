#include "src/cli/validate_commands.h"

#include <cstdio>

#include "src/cli/common.h"
#include "src/core/time_step.h"
#include "src/sim/backends.h"
#include "src/sim/filling.h"

namespace silo::cli {
namespace {

void print_derived(const Scenario& s, Solver solver) {
  const TimeStepBounds b = time_step_bounds(s.contact, s.walls, disc_mass(s.grains.density, s.smallest_radius));
  if (s.scene.given) {
    std::printf("explicit scene: %zu grains, %zu wall segments, gravity %g\n", s.scene.grains.size(), s.scene.walls.size(),
                s.gravity);
  } else {
    std::printf("grains: %d, fill height ~ %.1f (solid fraction %.2f assumed)\n", s.grains.count, s.silo.fill_height,
                kSettledSolidFraction);
    std::printf("outlet: D = %g, e = %g, s = %g (corners at x = %g and %g)\n", s.silo.outlet.width, s.silo.outlet.center,
                s.silo.outlet.gap_to_right_wall, s.silo.outlet.center - s.silo.outlet.width / 2,
                s.silo.outlet.center + s.silo.outlet.width / 2);
  }
  if (solver == Solver::Rigid) {
    std::printf("time step: dt = %g for Box2D's rigid solver (%d velocity, %d position iterations; no contact time "
                "to resolve, the soft-contact bounds do not apply)\n",
                s.time.dt, s.rigid.velocity_iterations, s.rigid.position_iterations);
  } else {
    std::printf("contact duration of the lightest pair: %.4g (%.1f steps); against a wall: %.4g (%.1f steps)\n",
                b.contact_duration_pair, b.contact_duration_pair / s.time.dt, b.contact_duration_wall,
                b.contact_duration_wall / s.time.dt);
    std::printf("time step: dt = %g; stability bound %.4g (%s); accuracy bound %.4g (%g steps per contact)\n", s.time.dt,
                b.stability, b.stability_limited_by.c_str(), b.accuracy, kMinStepsPerContact);
  }
  std::printf("fastest grain the scene allows: %.4g (%.3g smallest radii per step)\n", s.largest_speed,
              s.largest_speed * s.time.dt / s.smallest_radius);
  if (s.scene.given) {
    std::printf("steps: %.3g\n", s.time.duration / s.time.dt);
    return;
  }
  const double steps = (s.time.transient + s.time.duration) / s.time.dt;
  std::printf("per member: up to %.3g settling + %.3g flowing steps; %d members: up to %.3g particle-steps\n",
              s.filling.max_settle_time / s.time.dt, steps, s.ensemble.members,
              (s.filling.max_settle_time / s.time.dt + steps) * s.grains.count * s.ensemble.members);
}

}  // namespace

CLI::App* add_validate_command(CLI::App& app, ValidateOptions& o) {
  auto* c = app.add_subcommand("validate", "check a scenario (and overrides) without running it");
  c->add_option("scenario", o.file, "scenario JSON file")->required();
  c->add_option("--set", o.sets, "override a scenario key (repeatable)");
  c->add_option("--backend", o.backend, "check the time step for this backend (default native)");
  return c;
}

int validate_command(const ValidateOptions& o) {
  make_backend(o.backend, GrainState{}, BackendConfig{}, {}, nullptr);  // names the choices if unknown
  refuse_repeated_keys(o.sets);
  const Scenario s = load_scenario(o.file, o.sets, solver_of(o.backend));
  print_warnings(s);
  std::printf("%s: valid\n", o.file.c_str());
  print_derived(s, solver_of(o.backend));
  std::printf("resolved scenario:\n%s\n", s.resolved.dump(2).c_str());
  return 0;
}

CLI::App* add_keys_command(CLI::App& app) { return app.add_subcommand("keys", "list every scenario key with its default"); }

int keys_command() {
  for (const auto& k : scenario_keys())
    std::printf("%-34s %-10s %s\n", k.path.c_str(), k.default_value.dump().c_str(), k.help.c_str());
  return 0;
}

}  // namespace silo::cli
