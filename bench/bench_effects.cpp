// What each effect costs: particle-steps per second of the paper's silo (13200 grains, D = 10,
// flowing) with all effects on and with each switched off in turn, every row timed from the same
// flowing state. The repetitions go round the rows (a slow spell of this noisy machine hits every
// row alike); median of 7 repetitions of 2000 steps, min and max beside it.
//   ./build/bench/silo_bench_effects [--steps N] [--repeats R]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "native_backend/native_backend.h"
#include "src/member_run.h"
#include "src/outlet_profile.h"
#include "src/random.h"
#include "src/scenario.h"

using namespace silo;

namespace {

struct Flowing {
  Scenario s;
  SiloGeometry geometry;
  GrainState state;
};

// Fill, settle 2 time units closed, open, flow 1 time unit: a flowing state (not the paper's
// settled one, which takes ~25 time units; the cost per step depends on the contacts, not on that).
Flowing prepare(const std::vector<std::string>& sets) {
  Flowing f{parse_scenario("{}", "paper_D10.json", sets), {}, {}};
  SiloSetup silo = make_silo(f.s, "native", member_seed(f.s.ensemble.seed, 0));
  silo.backend->advance(20000);
  silo.backend->set_walls(silo.geometry.walls(false));
  silo.backend->advance(10000);
  f.geometry = silo.geometry;
  f.state = silo.backend->state();
  return f;
}

struct Row {
  std::string name;
  const Flowing* state;
  Effects effects;
  bool sample;
  std::vector<double> rates;
  double median() const { return rates[rates.size() / 2]; }
};

double time_once(const Row& row, long steps) {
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
  return static_cast<double>(f.state.size()) * static_cast<double>(steps) / sec;
}

}  // namespace

int main(int argc, char** argv) {
  long steps = 2000;
  int repeats = 7;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--steps")) steps = std::stol(argv[i + 1]);
    if (!std::strcmp(argv[i], "--repeats")) repeats = std::stoi(argv[i + 1]);
  }
  std::printf("preparing the flowing paper silo (13200 grains, D = 10) ...\n");
  const Flowing poly = prepare({});
  const Flowing mono = prepare({"grains.polydispersity=0"});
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
  std::printf("| effects | particle-steps/s (median) | min | max | vs all on |\n|---|---|---|---|---|\n");
  for (const auto& r : rows) {
    const double ref = r.state == &mono ? rows[7].median() : rows[0].median();
    std::printf("| %s | %.3g | %.3g | %.3g | %.2fx |\n", r.name.c_str(), r.median(), r.rates.front(), r.rates.back(),
                r.median() / ref);
  }
  return 0;
}
