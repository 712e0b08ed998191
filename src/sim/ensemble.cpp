#include "src/sim/ensemble.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include "src/core/atomic_file.h"
#include "src/core/console.h"
#include "src/sim/stability_monitor.h"
#include "src/core/startup_cpus.h"

namespace silo {
namespace {

std::string numbered(const std::string& dir, const char* sub, int member, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s/member_%04d%s", sub, member, ext);
  return (std::filesystem::path(dir) / name).string();
}

}  // namespace

std::string member_file(const std::string& dir, int member) { return numbered(dir, "members", member, ".json"); }
std::string checkpoint_file(const std::string& dir, int member) { return numbered(dir, "checkpoints", member, ".ckpt"); }
std::string failure_file(const std::string& dir, int member) { return numbered(dir, "failed", member, "_last_good.csv"); }

std::optional<MemberResult> finished_member(const std::string& dir, const Scenario& s, const std::string& backend, int member) {
  const std::string path = member_file(dir, member);
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    const auto j = nlohmann::json::parse(in);
    if (j.at("fingerprint").get<std::string>() != member_fingerprint(s, backend, member)) return std::nullopt;
    return member_result_from_json(j.at("result"));
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": unreadable member result (" + e.what() + "); delete it to recompute the member");
  }
}

MemberOutcome run_member_in_folder(const Scenario& s, const std::string& backend, const std::string& dir, int member,
                                   RunControl c) {
  MemberOutcome out;
  MemberRun run(s, backend, member);
  c.checkpoint_path = checkpoint_file(dir, member);
  c.failure_path = failure_file(dir, member);
  if (member != 0) c.dump_every = 0;
  if (c.dump_every > 0) c.dump_dir = (std::filesystem::path(dir) / "dump").string();
  if (std::filesystem::exists(c.checkpoint_path)) {
    run.load_checkpoint(c.checkpoint_path);
    out.resumed = true;
  }
  if (!run.run(c)) return out;  // stopped; its checkpoint is written
  write_file_atomically(member_file(dir, member),
                        nlohmann::json{{"fingerprint", run.fingerprint()}, {"result", to_json(run.result())}}.dump() + "\n");
  std::filesystem::remove(c.checkpoint_path);
  // Member 0's grains at the end, for a picture of the flow (silo plot, Fig. 1b of the paper).
  if (member == 0) write_file_atomically((std::filesystem::path(dir) / "snapshot.csv").string(), grains_csv(run.backend().state()));
  out.result = run.result();
  return out;
}

EnsembleResult run_ensemble(const Scenario& s, const std::string& backend, const EnsembleOptions& opt) {
  const int m = s.ensemble.members;
  const int threads = members_at_once(opt.threads, m);
  const int member_threads = threads_per_member(opt.threads, m);  // e.g. one member on every core
  const bool files = !opt.dir.empty();
  EnsembleResult out;
  std::vector<std::optional<MemberResult>> done(static_cast<std::size_t>(m));
  std::atomic<long> particle_steps{0};
  std::atomic<int> members_done{0}, resumed{0};
  std::atomic<bool> stop_all{false};  // a member failed: the others checkpoint and stop
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex mutex;
  const auto t0 = std::chrono::steady_clock::now();

  if (files)
    for (int k = 0; k < m; ++k)
      if (auto r = finished_member(opt.dir, s, backend, k)) {
        done[static_cast<std::size_t>(k)] = std::move(r);
        ++out.reused, ++members_done;
      }

  auto stopping = [&] { return stop_all.load() || (opt.stop && opt.stop->load()); };
  // Stop requests from the user and from a failing member reach a running member through one flag.
  std::atomic<bool> member_stop{false};
  auto worker = [&] {
    for (int k; (k = next++) < m;) {
      if (done[static_cast<std::size_t>(k)]) continue;
      if (stopping()) break;
      try {
        RunControl c;
        c.stop = &member_stop;
        c.particle_steps = &particle_steps;
        c.checkpoint_minutes = opt.checkpoint_minutes;
        c.checkpoint_steps = opt.checkpoint_steps;
        c.settled_dir = opt.settled_dir;
        c.dump_every = opt.dump_every;
        c.threads = member_threads;
        std::optional<MemberResult> result;
        if (files) {
          MemberOutcome o = run_member_in_folder(s, backend, opt.dir, k, c);
          if (o.resumed) ++resumed;
          result = std::move(o.result);
        } else {
          MemberRun run(s, backend, k);
          if (run.run(c)) result = run.result();
        }
        if (!result) break;  // stopped; its checkpoint is written
        done[static_cast<std::size_t>(k)] = std::move(result);
        ++members_done;
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
        stop_all = true;
      }
    }
  };
  std::vector<std::thread> pool = start_workers(threads, [&](int) { worker(); });

  // Progress on stderr while the members run (the estimate of the total assumes full settling);
  // the loop also relays a stop request to the running members.
  const double dt = s.time.dt;
  const double flowing = s.clogging.on() ? s.clogging.max_time : s.time.transient + s.time.duration;
  const double steps_per_member = (s.filling.max_settle_time + flowing) / dt;
  const double total = steps_per_member * s.grains.count * (m - out.reused);
  auto last = t0, last_report = t0;
  auto report = [&](std::chrono::steady_clock::time_point now) {
    if (!opt.on_progress) return;
    last_report = now;
    opt.on_progress({members_done.load(), m, static_cast<double>(particle_steps.load()) / s.grains.count * dt,
                     std::chrono::duration<double>(now - t0).count()});
  };
  while (members_done.load() < m) {
    if (stopping()) {
      member_stop = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report > std::chrono::milliseconds(200)) report(now);
    if (opt.verbose && now - last > std::chrono::seconds(3)) {
      last = now;
      const double elapsed = std::chrono::duration<double>(now - t0).count();
      const double steps = static_cast<double>(particle_steps.load());
      const double rate = steps / elapsed;
      console::progress("members %d/%d done, simulated %.1f of at most %.1f time units, %.3g particle-steps/s, "
                   "%.0f s elapsed, at most %.0f s left\n",
                   members_done.load(), m, steps / s.grains.count * dt, steps_per_member * dt * (m - out.reused), rate,
                   elapsed, rate > 0 ? std::max(0.0, (total - steps) / rate) : 0.0);
    }
  }
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  report(std::chrono::steady_clock::now());
  for (auto& r : done)
    if (r) out.members.push_back(std::move(*r));
  out.resumed = resumed.load();
  out.interrupted = static_cast<int>(out.members.size()) < m;
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace silo
