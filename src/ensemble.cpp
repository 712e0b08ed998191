#include "src/ensemble.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include "src/backend.h"
#include "src/filling.h"
#include "src/random.h"
#include "src/scene_events.h"

namespace silo {

ProfileSums MemberResult::total() const {
  ProfileSums t;
  for (const auto& b : blocks) t.add(b);
  return t;
}

namespace {

double mean_kinetic_energy(const GrainState& s) {
  double e = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double inertia = 0.5 * s.mass[i] * s.radius[i] * s.radius[i];
    e += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + 0.5 * inertia * s.omega[i] * s.omega[i];
  }
  return s.size() ? e / static_cast<double>(s.size()) : 0;
}

// A non-finite value means the integration blew up: stop with the step and the grain.
void check_finite(const GrainState& s, long step) {
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.vx[i]) || !std::isfinite(s.vy[i]) ||
        !std::isfinite(s.omega[i]))
      throw std::runtime_error("integration became unstable: grain " + std::to_string(s.id[i]) +
                               " has a non-finite state at step " + std::to_string(step) +
                               " (reduce time.dt, or check contact.stiffness and the masses)");
}

long steps_for(double time, double dt) { return static_cast<long>(std::llround(time / dt)); }

}  // namespace

SiloSetup make_silo(const Scenario& s, const std::string& backend, std::uint64_t seed) {
  SiloSetup silo;
  silo.geometry = SiloGeometry::from(s);
  Rng rng(seed);
  GrainState grains = fill_silo(s, silo.geometry, rng);
  silo.events = std::make_unique<SceneEvents>(silo.geometry, s.reinsertion.below, s.time.dt, splitmix64(seed));
  const BackendConfig cfg{s.contact, s.walls, s.gravity, s.time.dt};
  silo.backend = make_backend(backend, std::move(grains), cfg, silo.geometry.walls(true), silo.events.get());
  return silo;
}

MemberResult run_member(const Scenario& s, const std::string& backend_name, int member, Progress* progress) {
  const auto t0 = std::chrono::steady_clock::now();
  MemberResult res;
  res.member = member;
  res.seed = member_seed(s.ensemble.seed, member);

  SiloSetup silo = make_silo(s, backend_name, res.seed);
  const SiloGeometry& geom = silo.geometry;
  SceneEvents& events = *silo.events;
  Backend* backend = silo.backend.get();
  const auto n = static_cast<long>(backend->state().size());
  auto advance = [&](long steps) {
    backend->advance(steps);
    if (progress) progress->particle_steps += steps * n;
  };

  // Settling, outlet closed.
  const long settle_max = steps_for(s.filling.max_settle_time, s.time.dt);
  const long chunk = 1000;
  while (res.settle_steps < settle_max) {
    const long k = std::min(chunk, settle_max - res.settle_steps);
    advance(k);
    res.settle_steps += k;
    check_finite(backend->state(), backend->steps_done());
    if (mean_kinetic_energy(backend->state()) < s.filling.settled_kinetic_energy) break;
  }
  res.settled_kinetic_energy = mean_kinetic_energy(backend->state());

  // The outlet opens.
  backend->set_walls(geom.walls(false));
  events.reinserted = 0;
  res.transient_steps = steps_for(s.time.transient, s.time.dt);
  for (long done = 0; done < res.transient_steps; done += chunk) {
    advance(std::min(chunk, res.transient_steps - done));
    check_finite(backend->state(), backend->steps_done());
  }

  // Sampling.
  const OutletProfile profile(s, geom);
  const long snapshots = std::max(0L, steps_for(s.time.duration, s.time.dt * s.time.sample_every));
  res.sampling_steps = snapshots * s.time.sample_every;
  res.blocks.resize(kTimeBlocks);
  for (auto& b : res.blocks) b.resize(profile.bins().size());
  for (long snap = 0; snap < snapshots; ++snap) {
    ProfileSums& block = res.blocks[static_cast<std::size_t>(snap * kTimeBlocks / snapshots)];
    const long discharged_before = events.discharged;
    advance(s.time.sample_every);
    check_finite(backend->state(), backend->steps_done());
    profile.sample(backend->state(), block);
    block.discharged += static_cast<double>(events.discharged - discharged_before);
    block.duration += s.time.sample_every * s.time.dt;
  }
  res.reinserted = events.reinserted;
  res.lost = events.lost;  // settling included
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (progress) ++progress->members_done;
  return res;
}

EnsembleResult run_ensemble(const Scenario& s, const std::string& backend, int threads, bool verbose) {
  const int m = s.ensemble.members;
  threads = std::max(1, std::min(threads, m));
  EnsembleResult out;
  out.members.resize(static_cast<std::size_t>(m));
  Progress progress;
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto t0 = std::chrono::steady_clock::now();

  auto worker = [&] {
    for (int k; (k = next++) < m;) {
      try {
        out.members[static_cast<std::size_t>(k)] = run_member(s, backend, k, &progress);
      } catch (...) {
        std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = m;  // stop handing out work
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);

  // Progress on stderr while the members run (the estimate of the total assumes full settling).
  const double dt = s.time.dt;
  const double steps_per_member = (s.filling.max_settle_time + s.time.transient + s.time.duration) / dt;
  const double total = steps_per_member * s.grains.count * m;
  auto last = t0;
  while (progress.members_done.load() < m) {
    {
      std::lock_guard lock(failure_mutex);
      if (failure) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto now = std::chrono::steady_clock::now();
    if (verbose && now - last > std::chrono::seconds(3)) {
      last = now;
      const double elapsed = std::chrono::duration<double>(now - t0).count();
      const double done = static_cast<double>(progress.particle_steps.load());
      const double rate = done / elapsed;
      const double simulated = done / s.grains.count * dt;  // summed over members
      std::fprintf(stderr,
                   "[silo] members %d/%d done, simulated %.1f of at most %.1f time units, %.3g particle-steps/s, "
                   "%.0f s elapsed, at most %.0f s left\n",
                   progress.members_done.load(), m, simulated, steps_per_member * dt * m, rate, elapsed,
                   rate > 0 ? std::max(0.0, (total - done) / rate) : 0.0);
    }
  }
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace silo
