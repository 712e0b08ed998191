#include "src/cli/bench_command.h"
#include "src/cli/common.h"
#include "src/core/console.h"
#include "src/sim/backends.h"

#include <algorithm>
#include <stdexcept>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <sys/resource.h>

#include <nlohmann/json.hpp>

#include "engine/step_vectors.h"
#include "src/core/atomic_file.h"
#include "src/core/backend.h"
#include "src/core/checkpoint.h"
#include "src/sim/coarse_graining.h"
#include "src/sim/member_run.h"
#include "src/sim/outlet_profile.h"
#include "src/core/random.h"
#include "src/sim/scenario.h"
#include "src/core/silo_geometry.h"
#include "src/sim/stability_monitor.h"
#include "src/core/startup_cpus.h"
#include "version.h"

namespace silo::cli {
namespace {

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;
using nlohmann::json;

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

struct Repetition {
  double seconds = 0, sampling_seconds = 0;
  PhaseTimes phases;
  long contacts = -1, wall_contacts = -1;
  long rebuilds = -1;  // of the neighbour list during the timed steps
  std::size_t backend_bytes = 0;
  std::size_t grains = 0;
  long two_step_sweeps = -1, two_steps_declined = -1;  // native backend: sweeps that took two steps, or one where two could not be sure
  std::vector<double> thread_seconds;  // native backend on threads: each thread's time on its pairs
};

using TwoSteps = SweepSteps;

// The silo around `grains`, with `walls` added to its own (--tile, --stack), on `threads` threads;
// `two`: whether the native backend's sweeps over the grains may take two steps.
SiloSetup silo_with(const Scenario& s, const std::string& backend, const GrainState& grains, const std::vector<WallSegment>& walls,
                    int threads, TwoSteps two) {
  SiloSetup silo = silo_around(s, backend, member_seed(s.ensemble.seed, 0), grains, !s.effects.outlet);
  if (!walls.empty()) {
    std::vector<WallSegment> all = silo.geometry.walls(!s.effects.outlet);
    all.insert(all.end(), walls.begin(), walls.end());
    silo.backend->set_walls(all);
  }
  silo.backend->set_threads(threads);
  silo.backend->set_sweep_steps(two);
  return silo;
}

// Steps run untimed, once, before the copies of --tile and --stack are timed; every repetition
// then starts from the state they reach. Two reasons:
// - Order. tiled() and stacked() list the grains copy by copy; the native backend puts them in
//   the order of its cells every 100 steps (SoftSphereBackend::reorder_by_cell), as any simulation
//   has them after its first 100 steps. Timed in copy order, a wide silo's cost misleads: strips
//   of cells that cross two or three copies, and pairs across the strips' edges that copy order
//   keeps near.
// - The tiling's transient. The resting copies' former jets fall onto their closed bases, and the
//   fastest of those grains drive the Verlet list's rebuilds for the first few hundred steps.
constexpr long kSettleSteps = 1000;

GrainState settled_copies(const Scenario& s, const std::string& backend, const GrainState& grains,
                          const std::vector<WallSegment>& walls, int threads, TwoSteps two) {
  SiloSetup silo = silo_with(s, backend, grains, walls, threads, two);
  silo.backend->advance(kSettleSteps);
  return silo.backend->state();
}

// One repetition: the flowing state, `steps` steps with the run's sampling. `walls`, where not
// empty, are added to the silo's (--tile, --stack).
Repetition time_steps(const Scenario& s, const std::string& backend, const GrainState& grains, long steps, int threads,
                      TwoSteps two, bool phases, const std::vector<WallSegment>& walls) {
  SiloSetup silo = silo_with(s, backend, grains, walls, threads, two);
  Backend& b = *silo.backend;
  const OutletProfile profile(s, silo_geometry(s));
  ProfileSums sums;
  sums.resize(profile.bins().size());
  const FieldSampler field(field_grid(s), s.sampling.field_kernel);
  FieldSums field_sums;
  if (s.effects.sampling) field_sums.resize(field.grid().size());
  b.set_phase_timing(phases);
  Repetition r;
  const long rebuilds0 = b.neighbour_rebuilds();
  const auto t0 = clock_type::now();
  for (long done = 0; done < steps;) {
    const long k = std::min<long>(s.time.sample_every, steps - done);
    b.advance(k);
    done += k;
    if (!s.effects.sampling) continue;
    const auto ts = clock_type::now();
    profile.sample(b.state(), sums);
    if (!field_sums.sum_w.empty()) field.sample(b.state(), field_sums);
    r.sampling_seconds += std::chrono::duration<double>(clock_type::now() - ts).count();
  }
  r.seconds = std::chrono::duration<double>(clock_type::now() - t0).count();
  r.phases = b.phase_times();
  r.contacts = b.contact_count();
  if (rebuilds0 >= 0) r.rebuilds = b.neighbour_rebuilds() - rebuilds0;
  r.wall_contacts = b.wall_contact_count();
  r.backend_bytes = b.memory_bytes();
  r.grains = b.state().size();
  const SweepCounts sweeps = b.sweep_counts();
  r.two_step_sweeps = sweeps.two_step_sweeps, r.two_steps_declined = sweeps.two_steps_declined;
  r.thread_seconds = sweeps.thread_pair_seconds;
  return r;
}

// `copies` repetitions at once, each on `threads` threads.
std::vector<Repetition> concurrent(const Scenario& s, const std::string& backend, const GrainState& grains, long steps,
                                   int copies, int threads, TwoSteps two, bool phases, const std::vector<WallSegment>& walls) {
  std::vector<Repetition> out(static_cast<std::size_t>(copies));
  std::vector<std::thread> pool = start_workers(copies, [&](int t) {
    out[static_cast<std::size_t>(t)] = time_steps(s, backend, grains, steps, threads, two, phases, walls);
  });
  for (auto& th : pool) th.join();
  return out;
}

// Whether a grain of the flowing state stays in a copy that rests on a closed base or floor:
// not where it overlapped the base by more than any grain over the base's solid part did (in the
// outlet and the jet below it, closing the outlet would kick it out), so that the bottom layer
// stays on its support.
std::vector<char> resting_grains(const GrainState& g, const SiloGeometry& geometry) {
  double deepest = 0;  // the deepest a grain over the solid base overlaps it
  for (std::size_t i = 0; i < g.size(); ++i)
    if (!geometry.over_outlet(g.x[i]) && g.y[i] >= 0) deepest = std::max(deepest, g.radius[i] - g.y[i]);
  std::vector<char> keep(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) keep[i] = g.radius[i] - g.y[i] <= deepest;
  return keep;
}

// Copy t of the flowing state, shifted by (dx, dy), appended to `out`: only the grains kept, where
// `keep` is given. Ids stay distinct from copy to copy.
void append_copy(GrainState& out, const GrainState& g, int t, double dx, double dy, const std::vector<char>* keep) {
  const auto n = static_cast<std::uint32_t>(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (keep && !(*keep)[i]) continue;
    out.id.push_back(g.id[i] + static_cast<std::uint32_t>(t) * n);
    out.x.push_back(g.x[i] + dx), out.y.push_back(g.y[i] + dy), out.vx.push_back(g.vx[i]), out.vy.push_back(g.vy[i]);
    out.omega.push_back(g.omega[i]), out.radius.push_back(g.radius[i]), out.mass.push_back(g.mass[i]);
  }
}

// K copies of the flowing state side by side, in a silo K times as wide (the scaling table), K
// odd: the middle copy sits over the wide silo's one outlet and flows on. The others now rest on a
// closed base (resting_grains). A wall stands between neighbours (copy_walls), where each copy
// had its side walls: without them the packing unloads sideways, and a third of its contacts open
// within 300 steps. Each copy is shifted by a whole silo width.
GrainState tiled(const GrainState& g, const SiloGeometry& geometry, int k) {
  const std::vector<char> keep = resting_grains(g, geometry);
  GrainState out;
  for (int t = 0; t < k; ++t) append_copy(out, g, t, (t - 0.5 * (k - 1)) * geometry.width, 0, 2 * t + 1 == k ? nullptr : &keep);
  return out;
}

// K copies of the flowing state one above the other, each shifted up by the state's height and
// a diameter (the silo is as wide, K times as tall): the lowest flows through the outlet, each
// other rests on a closed floor (stack_floors) in place of the base (resting_grains).
GrainState stacked(const GrainState& g, const SiloGeometry& geometry, int k, double& rise) {
  const std::vector<char> keep = resting_grains(g, geometry);
  double top = 0;
  for (std::size_t i = 0; i < g.size(); ++i) top = std::max(top, g.y[i] + g.radius[i]);
  rise = top + 1;
  GrainState out;
  for (int t = 0; t < k; ++t) append_copy(out, g, t, 0, t * rise, t == 0 ? nullptr : &keep);
  return out;
}

// The floors of stacked()'s upper copies, across the silo's width (`tile` silos wide, with --tile).
std::vector<WallSegment> stack_floors(const SiloGeometry& g, int k, double rise, int tile) {
  std::vector<WallSegment> out;
  const double half = 0.5 * tile * g.width;
  for (int t = 1; t < k; ++t) out.push_back({{-half, t * rise}, {half, t * rise}});
  return out;
}

// The walls between the K copies of tiled().
std::vector<WallSegment> copy_walls(const SiloGeometry& g, int k) {
  std::vector<WallSegment> out;
  for (int t = 1; t < k; ++t) {
    const double x = (t - 0.5 * k) * g.width;
    out.push_back({{x, 0}, {x, g.wall_top}});
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

CLI::App* add_bench_command(CLI::App& app, BenchOptions& o) {
  auto* c = app.add_subcommand("bench", "time steady discharge: particle-steps/s (median, min, max), the time per step "
                                        "by phase, contacts and memory per grain");
  c->add_option("scenario", o.file, "scenario JSON file, e.g. scenarios/paper/centric_D10.json")->required();
  c->add_option("--backend", o.backend, "native (default), box2d or box2d_rigid");
  c->add_option("--set", o.sets, "override a scenario key (repeatable), e.g. --set grains.count=100000");
  c->add_option("--steps", o.steps, "steps timed per repetition (default 2000)")->check(positive());
  c->add_option("--repeats", o.repeats, "repetitions (default 5); the median is reported")->check(positive());
  c->add_option("--threads", o.threads, "threads inside the one silo (default 1); above 1, one-thread repetitions "
                                        "alternate with them and the speed-up is reported")->check(thread_count());
  c->add_option("--copies", o.copies, "copies run at once, as a sweep runs its members (default 1)")->check(positive());
  c->add_option("--tile", o.tile, "time K copies of the flowing state side by side in a K times wider silo (K odd), the middle one flowing through its outlet, "
                                  "timed after 1000 untimed steps that put the grains in the cells' order and let the others come to rest (the scaling table; default 1: the silo as it is)")->check(positive());
  c->add_option("--stack", o.stack, "time K copies of the flowing state one above the other in a K times taller silo, the lowest flowing "
                                   "through the outlet, each other on a closed floor; timed after 1000 untimed steps, as --tile; with --tile, K rows of its copies (default 1)")->check(positive());
  c->add_option("--cache", o.cache, "folder of the cached flowing states (default results/bench_cache)");
  c->add_option("--write-state", o.write_state, "write the flowing state's grains (id,x,y,vx,vy,omega,radius,mass) to this CSV");
  c->add_option("--from-state", o.from_state,
                "time from this flowing state (a CSV of --write-state) instead of the scenario's own: another contact law timed on the paper's state, without settling it anew")
      ->check(CLI::ExistingFile);
  c->add_option("--vectors", o.vectors, "the step's vectorised loops (the contact law, the kicks) on sse2 or avx2 "
                                       "(default: avx2 where the CPU has it; the same bits either way)")->check(CLI::IsMember({"sse2", "avx2"}));
  c->add_option("--two-steps", o.two_steps, "native backend: whether a sweep over the grains may take two steps (on, off; default auto: on one "
                                            "thread, from 262144 grains; the same bits either way)")->check(CLI::IsMember({"auto", "on", "off"}));
  c->add_flag("--json", o.json, "print one JSON object (particle_steps_per_second: the median)");
  return c;
}

int bench_command(const BenchOptions& o) {
  make_backend(o.backend, GrainState{}, BackendConfig{}, {}, nullptr);  // an unknown backend fails first
  if (o.tile % 2 == 0) throw std::invalid_argument("--tile: K must be odd (the middle copy flows through the outlet), got " + std::to_string(o.tile));
  refuse_repeated_keys(o.sets);
  const Scenario s = load_scenario(o.file, o.sets, solver_of(o.backend));
  if (s.scene.given) throw ScenarioError(o.file + ": silo bench times a silo; this is an explicit scene");
  if (o.vectors == "avx2" && !cpu_has_avx2()) throw std::invalid_argument("--vectors avx2: this CPU has no AVX2");
  if (!o.vectors.empty()) set_step_vectors(o.vectors == "avx2" ? StepVectors::avx2 : StepVectors::sse2);
  const char* vectors = name(step_vectors());
  const TwoSteps two = o.two_steps == "on" ? TwoSteps::always : o.two_steps == "off" ? TwoSteps::never : TwoSteps::automatic;
  fs::create_directories(o.cache);
  // Named by the scenario and backend, not the program version: versions are compared on one state.
  char name[64];
  std::snprintf(name, sizeof name, "%016llx.csv", static_cast<unsigned long long>(fnv1a(s.resolved.dump() + o.backend)));
  const std::string cache = (fs::path(o.cache) / (s.name + "_" + o.backend + "_" + name)).string();

  json prepared;
  const std::string state = o.from_state.empty() ? cache : o.from_state;
  if (!o.from_state.empty()) {
    prepared = {{"path", o.from_state}, {"loaded", true}, {"given", true}};
  } else if (fs::exists(cache)) {
    prepared = {{"path", cache}, {"loaded", true}};
  } else {
    // Filling, settling and the transient of member 0: the state every repetition starts from.
    if (!o.json) console::progress("bench: preparing the flowing state of %s (cached in %s)\n", s.name.c_str(), cache.c_str());
    const auto t0 = clock_type::now();
    MemberRun run(s, o.backend, 0);
    RunControl c;
    c.until_flowing = true;
    run.run(c);
    if (run.phase() != MemberRun::Phase::Sampling)
      throw ScenarioError(o.file + ": the silo did not reach steady discharge (it jammed or drained); nothing to time");
    write_file_atomically(cache, grains_csv(run.backend().state()));
    prepared = {{"path", cache}, {"loaded", false},
                {"seconds", std::chrono::duration<double>(clock_type::now() - t0).count()}};
  }

  // The cache is a text file of grains, not a checkpoint: another version of the program (which
  // refuses a checkpoint) times the very same state.
  GrainState grains = read_grains_csv(state);
  if (!o.write_state.empty()) write_file_atomically(o.write_state, grains_csv(grains));
  // --tile K: K copies of the flowing state side by side (tiled()): one wide silo, its middle copy
  // flowing through the one outlet, the others over a closed base, their grains still moving as
  // they flowed. The scenario is K times as wide, with the grains K times over (less those left
  // out), so that reinsertion spans the whole width.
  Scenario timed_scenario = s;
  std::vector<WallSegment> walls;
  // --stack K: K copies one above the other (stacked()), in a silo as wide and K times as tall.
  // Both: a row of --tile copies stacked K times (a wider and taller silo; the copies' walls
  // reach through every level). The copies settle once before they are timed (settled_copies).
  const SiloGeometry geometry = silo_geometry(s);
  if (o.tile > 1) {
    walls = copy_walls(geometry, o.tile);
    grains = tiled(grains, geometry, o.tile);
  }
  if (o.stack > 1) {
    double rise = 0;
    grains = stacked(grains, geometry, o.stack, rise);
    const std::vector<WallSegment> floors = stack_floors(geometry, o.stack, rise, o.tile);
    walls.insert(walls.end(), floors.begin(), floors.end());
  }
  if (!walls.empty()) {
    std::vector<std::string> sets = o.sets;
    if (o.tile > 1) sets.push_back("silo.width=" + std::to_string(s.silo.width * o.tile));
    sets.push_back("grains.count=" + std::to_string(grains.size()));
    timed_scenario = load_scenario(o.file, sets, solver_of(o.backend));
    grains = settled_copies(timed_scenario, o.backend, grains, walls, o.threads, two);
  }

  std::vector<double> speeds;   // per copy, particle-steps per second
  std::vector<double> speedups; // --threads T > 1: against the one-thread repetition just before
  std::vector<double> one_thread_speeds;  // ... those one-thread repetitions
  Repetition last;
  std::vector<double> thread_seconds;  // summed over the T-thread repetitions
  auto speed = [&](const Repetition& r) { return static_cast<double>(r.grains) * static_cast<double>(o.steps) / r.seconds; };
  for (int k = 0; k < o.repeats; ++k) {
    double one_thread = 0;
    if (o.threads > 1) one_thread = speed(concurrent(timed_scenario, o.backend, grains, o.steps, o.copies, 1, two, false, walls).front());
    const auto reps = concurrent(timed_scenario, o.backend, grains, o.steps, o.copies, o.threads, two, false, walls);
    for (const auto& r : reps) speeds.push_back(speed(r));
    if (o.threads > 1) speedups.push_back(speed(reps.front()) / one_thread), one_thread_speeds.push_back(one_thread);
    last = reps.front();
    const std::vector<double>& t = reps.front().thread_seconds;
    if (thread_seconds.size() < t.size()) thread_seconds.resize(t.size(), 0.0);
    for (std::size_t j = 0; j < t.size(); ++j) thread_seconds[j] += t[j];
  }
  // Each thread's time on its pairs a step, and the slowest's against the mean: what a barrier
  // waits for (the cut balances these; the host's noise unbalances single steps).
  std::vector<double> thread_ms_per_step;
  double thread_mean = 0, thread_max = 0;
  for (double t : thread_seconds) {
    thread_ms_per_step.push_back(1e3 * t / (static_cast<double>(o.steps) * o.repeats));
    thread_mean += thread_ms_per_step.back() / static_cast<double>(thread_seconds.size()), thread_max = std::max(thread_max, thread_ms_per_step.back());
  }
  const Repetition timed = concurrent(timed_scenario, o.backend, grains, o.steps, o.copies, o.threads, two, true, walls).front();
  const double n = static_cast<double>(last.grains);
  const double med = median(speeds);
  const double steps = static_cast<double>(o.steps);
  const double timed_speed = n * steps / timed.seconds;
  // On a machine whose host takes time from one core now and then, a team waits for that core at
  // every barrier: the ratio of the fastest repetitions on T threads and on one is the speed-up
  // of the code, the median ratio that of the machine as it was.
  const double fastest_speedup = one_thread_speeds.empty() ? 0.0
                                                           : *std::max_element(speeds.begin(), speeds.end()) /
                                                                 *std::max_element(one_thread_speeds.begin(), one_thread_speeds.end());
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double peak_rss = static_cast<double>(usage.ru_maxrss) * 1024;

  const PhaseTimes& p = timed.phases;
  const std::vector<std::pair<const char*, double>> phases = {
      {"neighbour_search", p.neighbour_search}, {"pair_forces", p.pair_forces},   {"wall_forces", p.wall_forces},
      {"integration", p.integration},           {"scene_events", p.scene_events}, {"sampling", timed.sampling_seconds}};
  json phase_json = json::object();
  const bool split = p.total() > 0;
  for (const auto& [k, v] : phases) phase_json[k] = {{"seconds_per_step", v / steps}, {"fraction", v / timed.seconds}};
  const json out = {
      {"program", "silo-dem"},
      {"version", kVersion},
      {"git", kGitDescribe},
      {"scenario_file", o.file},
      {"scenario", timed_scenario.resolved},
      {"overrides", o.sets},
      {"backend", o.backend},
      {"grains", last.grains},
      {"steps", o.steps},
      {"repeats", o.repeats},
      {"threads", o.threads},
      {"copies", o.copies},
      {"tile", o.tile},
      {"stack", o.stack},
      {"speedup_over_one_thread", speedups.empty() ? json(nullptr) : json(median(speedups))},
      {"speedup_over_one_thread_all", speedups},
      {"speedup_of_fastest_repetitions", speedups.empty() ? json(nullptr) : json(fastest_speedup)},
      {"one_thread_particle_steps_per_second_all", one_thread_speeds},
      {"machine", {{"cpu", cpu_model()}, {"hardware_threads", std::thread::hardware_concurrency()}, {"compiler", __VERSION__},
                   {"step_vectors", vectors},
                   {"omp_proc_bind", std::getenv("OMP_PROC_BIND") ? std::getenv("OMP_PROC_BIND") : ""}}},
      {"particle_steps_per_second", med},
      {"particle_steps_per_second_min", *std::min_element(speeds.begin(), speeds.end())},
      {"particle_steps_per_second_max", *std::max_element(speeds.begin(), speeds.end())},
      {"particle_steps_per_second_all", speeds},
      {"particle_steps_per_second_note", "per copy (one silo on --threads threads); with --copies C, C ran at once"},
      {"seconds_per_step", n / med},
      {"phases", split ? phase_json : json(nullptr)},
      {"phase_timing_overhead", split ? med / timed_speed - 1 : 0.0},
      {"contacts_per_grain", last.contacts >= 0 ? json(static_cast<double>(last.contacts) / n) : json(nullptr)},
      {"wall_contacts_per_grain", last.wall_contacts >= 0 ? json(static_cast<double>(last.wall_contacts) / n) : json(nullptr)},
      {"backend_bytes_per_grain", static_cast<double>(last.backend_bytes) / n},
      {"two_steps", o.two_steps},
      {"steps_taken_two_a_sweep", last.two_step_sweeps >= 0 ? json(2 * last.two_step_sweeps) : json(nullptr)},
      {"sweeps_kept_to_one_step", last.two_steps_declined >= 0 ? json(last.two_steps_declined) : json(nullptr)},
      {"thread_pair_ms_per_step", thread_ms_per_step},
      {"neighbour_rebuilds_per_100_steps", last.rebuilds >= 0 ? json(100.0 * static_cast<double>(last.rebuilds) / steps) : json(nullptr)},
      {"peak_rss_bytes", peak_rss},
      {"flowing_state", prepared},
  };
  if (o.json) {
    console::out("%s\n", out.dump(2).c_str());
    return 0;
  }
  console::out("bench: %s, %zu grains, backend %s, %ld steps x %d repetitions, %d thread(s) per silo, %d cop%s at once\n",
              s.name.c_str(), last.grains, o.backend.c_str(), o.steps, o.repeats, o.threads, o.copies, o.copies == 1 ? "y" : "ies");
  console::out("machine: %s, %u hardware threads, g++ %s; step vectors %s\n", cpu_model().c_str(), std::thread::hardware_concurrency(),
              __VERSION__, vectors);
  console::out("flowing state: %s (%s)\n", state.c_str(),
              prepared["loaded"].get<bool>() ? "loaded" : ("prepared in " + std::to_string(static_cast<int>(prepared["seconds"].get<double>())) + " s").c_str());
  console::out("particle-steps/s per copy: median %.3g (min %.3g, max %.3g)\n", med, out["particle_steps_per_second_min"].get<double>(),
              out["particle_steps_per_second_max"].get<double>());
  if (!speedups.empty())
    console::out("speed-up on %d threads over one: median %.2fx (min %.2f, max %.2f; one-thread repetitions alternated)\n",
                o.threads, median(speedups), *std::min_element(speedups.begin(), speedups.end()),
                *std::max_element(speedups.begin(), speedups.end()));
  if (!speedups.empty())
    console::out("one thread: median %.3g (min %.3g, max %.3g); the fastest repetitions' ratio %.2fx\n", median(one_thread_speeds),
                *std::min_element(one_thread_speeds.begin(), one_thread_speeds.end()),
                *std::max_element(one_thread_speeds.begin(), one_thread_speeds.end()), fastest_speedup);
  console::out("time per step: %.3g ms", 1e3 * n / med);
  if (split) {
    console::out("; by phase (one repetition with the phase clock, %.1f%% slower):\n", 100 * (med / timed_speed - 1));
    for (const auto& [k, v] : phases) console::out("  %-17s %8.3f ms  %5.1f%%\n", k, 1e3 * v / steps, 100 * v / timed.seconds);
  } else {
    console::out(" (this backend has no phase clock; sampling %.1f%%)\n", 100 * timed.sampling_seconds / timed.seconds);
  }
  if (last.contacts >= 0)
    console::out("contacts per grain: %.3f (of which walls %.3f)\n", static_cast<double>(last.contacts) / n,
                static_cast<double>(last.wall_contacts) / n);
  if (!thread_ms_per_step.empty() && thread_mean > 0) {
    console::out("threads' pairs a step:");
    for (double t : thread_ms_per_step) console::out(" %.3f", t);
    console::out(" ms (the slowest %.3fx the mean)\n", thread_max / thread_mean);
  }
  if (last.rebuilds >= 0) console::out("neighbour list rebuilds: %.1f per 100 steps\n", 100.0 * static_cast<double>(last.rebuilds) / steps);
  if (last.two_step_sweeps >= 0)
    console::out("two steps a sweep (%s): %ld of the %ld steps; %ld sweeps kept to one step (its end might have needed a new list or the scene)\n",
                o.two_steps.c_str(), 2 * last.two_step_sweeps, o.steps, last.two_steps_declined);
  console::out("memory: %.0f bytes per grain in the backend; peak resident %.1f MiB (%.0f bytes per grain, all included)\n",
              static_cast<double>(last.backend_bytes) / n, peak_rss / (1 << 20), peak_rss / n);
  return 0;
}

}  // namespace silo::cli
