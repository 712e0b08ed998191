// What each effect costs: particle-steps per second of the paper's silo (13200 grains, D = 10,
// flowing) with all effects on and with each switched off in turn, every row timed from the same
// flowing state. The repetitions go round the rows (a slow spell of this noisy machine hits every
// row alike); median of 7 repetitions of 2000 steps, min and max beside it.
//   ./build/bench/silo_bench_effects --state FILE --equal-state FILE [--steps N] [--repeats R]
// The states are silo bench's flowing states (filling, settling, 50 time units of transient):
//   ./build/silo bench scenarios/paper/centric_D10.json --steps 10 --repeats 1 --write-state FILE
//   ... the same with --set grains.polydispersity=0 for --equal-state
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "native_backend/native_backend.h"
#include "src/sim/outlet_profile.h"
#include "src/core/scene_events.h"
#include "src/sim/scenario.h"
#include "src/sim/stability_monitor.h"

using namespace silo;

namespace {

struct Flowing {
  Scenario s;
  SiloGeometry geometry;
  GrainState state;
};

// A flowing state of silo bench (--write-state), in the paper silo with `sets`.
Flowing load(const std::string& path, const std::vector<std::string>& sets) {
  Flowing f{parse_scenario("{}", "paper_D10.json", sets), {}, {}};
  f.geometry = silo_geometry(f.s);
  f.state = read_grains_csv(path);
  return f;
}

struct Row {
  std::string name;
  const Flowing* state;
  Effects effects;
  bool sample;
  std::vector<double> rates;
  double contacts_per_grain = 0;  // at the end of the last repetition
  double median() const { return rates[rates.size() / 2]; }
};

double time_once(Row& row, long steps) {
  const Flowing& f = *row.state;
  const Effects& fx = row.effects;
  SceneEvents events(f.geometry, f.s.reinsertion.below, f.s.time.dt, f.s.gravity, 7, fx.reinsertion);
  NativeBackend b(f.state, BackendConfig{f.s.contact, f.s.walls, fx.gravity ? f.s.gravity : 0.0, f.s.time.dt, fx, {}},
                  f.geometry.walls(false), &events);
  const OutletProfile profile(f.s, f.geometry);
  ProfileSums sums;
  sums.resize(profile.bins().size());
  const auto t0 = std::chrono::steady_clock::now();
  for (long done = 0; done < steps; done += 100) {
    b.advance(100);
    if (row.sample) profile.sample(b.state(), sums);
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  row.contacts_per_grain = static_cast<double>(b.contact_count()) / static_cast<double>(b.state().size());
  return static_cast<double>(f.state.size()) * static_cast<double>(steps) / sec;
}

}  // namespace

int main(int argc, char** argv) {
  long steps = 2000;
  int repeats = 7;
  std::string state, equal_state;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--steps")) steps = std::stol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeats")) repeats = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--state")) state = argv[i + 1];
    else if (!std::strcmp(argv[i], "--equal-state")) equal_state = argv[i + 1];
    else {
      std::fprintf(stderr, "silo_bench_effects: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (state.empty() || equal_state.empty()) {
    std::fprintf(stderr, "silo_bench_effects: needs --state FILE and --equal-state FILE (see the head of bench/bench_effects.cpp)\n");
    return 2;
  }
  const Flowing poly = load(state, {});
  const Flowing mono = load(equal_state, {"grains.polydispersity=0"});
  const Effects on;
  auto off = [&](auto change) {
    Effects e = on;
    change(e);
    return e;
  };
  std::vector<Row> rows = {
      {"all on (the paper)", &poly, on, true, {}},
      {"gravity off", &poly, off([](Effects& e) { e.gravity = false; }), true, {}},
      {"rotation off (friction on: sliding, no spin)", &poly, off([](Effects& e) { e.rotation = false; }), true, {}},
      {"friction off (rotation on)", &poly, off([](Effects& e) { e.friction = false; }), true, {}},
      {"normal damping off (so no friction, no rotation)", &poly,
       off([](Effects& e) { e.normal_damping = e.friction = e.rotation = false; }), true, {}},
      {"sampling off", &poly, on, false, {}},
      {"reinsertion off", &poly, off([](Effects& e) { e.reinsertion = false; }), true, {}},
      {"all on, equal grains (p = 0)", &mono, on, true, {}},
      {"polydispersity off, equal grains", &mono, off([](Effects& e) { e.polydispersity = false; }), true, {}},
  };
  for (int k = 0; k < repeats; ++k)
    for (auto& r : rows) r.rates.push_back(time_once(r, steps));
  for (auto& r : rows) std::sort(r.rates.begin(), r.rates.end());
  std::printf("\nmachine: %u hardware threads, 1 thread used; %ld steps x %d repetitions per row, interleaved\n",
              std::thread::hardware_concurrency(), steps, repeats);
  std::printf("| effects | particle-steps/s (median) | min | max | vs all on | contacts/grain |\n|---|---|---|---|---|---|\n");
  for (const auto& r : rows) {
    const double ref = r.state == &mono ? rows[7].median() : rows[0].median();
    std::printf("| %s | %.3g | %.3g | %.3g | %.2fx | %.2f |\n", r.name.c_str(), r.median(), r.rates.front(), r.rates.back(),
                r.median() / ref, r.contacts_per_grain);
  }
  return 0;
}
