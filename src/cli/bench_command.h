#pragma once
// silo bench SCENARIO: the speed of steady discharge.
//  - The flowing state (filling, settling, the transient of member 0) is prepared once and cached
//    as its grains (--cache, default results/bench_cache/), named by the scenario and backend, so
//    repeated benchmarks skip it and other versions of the program time the very same state.
//  - Each repetition builds the silo around those grains, outlet open, and times --steps steps, sampling the outlet profile (and
//    the field) every time.sample_every steps as a run does; the headline is the median
//    particle-steps per second over --repeats repetitions, min and max beside it.
//  - One further repetition with the phase clock on splits a step into neighbour search, pair
//    forces, walls, integration, scene events and sampling (its overhead is reported).
//  - --threads T runs the one silo on T threads (the same bits as on one); the repetitions then
//    alternate with repetitions on one thread, and the median ratio is the speed-up.
//  - --tile K times K copies of the flowing state side by side in a K times wider silo (K odd):
//    the middle copy flows through the outlet, the others rest on the closed base. The cost per
//    particle-step from 1e4 to 1e6 grains (docs/PERFORMANCE.md).
//  - --stack K times K copies one above the other in the same silo, each on a closed floor but
//    the lowest, which flows: a K times taller silo, for the same table. With --tile, K rows of
//    its copies: a wider and taller silo.
//  - --copies C runs C copies at once, as a sweep's members run: the speed per copy under that
//    load.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace silo::cli {

struct BenchOptions {
  std::string file, backend = "native", cache = "results/bench_cache";
  std::string write_state;  // the flowing state's grains as CSV (bench/lammps_compare.sh starts LAMMPS from it)
  std::string from_state;   // time from these grains instead of the scenario's own flowing state
  std::vector<std::string> sets;
  long steps = 2000;
  int repeats = 5, threads = 1, copies = 1, tile = 1, stack = 1;
  std::string vectors;  // sse2 or avx2 (engine/step_vectors.h); empty: the CPU's best
  std::string two_steps = "auto";  // auto, on or off (native backend: SoftSphereBackend::set_two_steps)
  bool json = false;
};

CLI::App* add_bench_command(CLI::App& app, BenchOptions& o);
int bench_command(const BenchOptions& o);

}  // namespace silo::cli
