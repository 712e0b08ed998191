#include "src/verify/lammps_reference.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "src/core/atomic_file.h"
#include "src/core/console.h"
#include "src/core/random.h"
#include "src/core/startup_cpus.h"
#include "src/sim/filling.h"
#include "src/sim/outlet_profile.h"
#include "src/verify/lammps_deck.h"

namespace silo {

namespace {

bool shell_ok(const std::string& command) { return std::system(command.c_str()) == 0; }

// Open MPI starts a daemon for a single process unless told not to: 2.8 s against 0.65 s a start.
const char* kLmp = "OMPI_MCA_ess_singleton_isolated=1 lmp";

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string log_tail(const std::filesystem::path& log, int lines) {
  std::ifstream in(log);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > static_cast<std::size_t>(lines) ? all.size() - lines : 0; i < all.size(); ++i)
    out += "\n  " + all[i];
  return out;
}

// Runs one deck in `folder`; lmp's own output goes to its log.
void run_deck(const std::filesystem::path& folder, const std::string& deck, const std::string& log) {
  const std::string cmd = "cd " + quoted(folder.string()) + " && " + kLmp + " -in " + deck + " -log " + log + " -screen none" +
                          " > lmp_" + deck + ".out 2>&1";
  if (!shell_ok(cmd))
    throw std::runtime_error("lammps: " + (folder / deck).string() + " failed; the end of " + (folder / log).string() + ":" +
                             log_tail(folder / log, 8) + log_tail(folder / ("lmp_" + deck + ".out"), 4));
}

// The value after `tag` on the line of LAMMPS' log that starts with it.
std::vector<double> tagged_line(const std::filesystem::path& log, const std::string& tag) {
  std::ifstream in(log);
  for (std::string l; std::getline(in, l);)
    if (l.rfind(tag + " ", 0) == 0) {
      std::istringstream f(l.substr(tag.size()));
      std::vector<double> v;
      for (double x; f >> x;) v.push_back(x);
      return v;
    }
  throw std::runtime_error("lammps: " + log.string() + " has no line \"" + tag + " ...\"");
}

// One snapshot of a text dump "ITEM: ATOMS id x y vx vy radius"; false at the end.
bool read_snapshot(std::istream& in, long& step, GrainState& st) {
  std::string line;
  if (!std::getline(in, line)) return false;
  if (line != "ITEM: TIMESTEP") throw std::runtime_error("lammps: flow.dump: expected ITEM: TIMESTEP, got " + line);
  long n = 0;
  in >> step;
  std::getline(in, line), std::getline(in, line);  // rest of the line, "ITEM: NUMBER OF ATOMS"
  in >> n;
  std::getline(in, line);
  for (int k = 0; k < 4; ++k) std::getline(in, line);  // the box (a header and three lines)
  std::getline(in, line);
  if (line.rfind("ITEM: ATOMS id x y vx vy radius", 0) != 0) throw std::runtime_error("lammps: flow.dump: unexpected columns " + line);
  st.reset(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    double id = 0;
    in >> id >> st.x[i] >> st.y[i] >> st.vx[i] >> st.vy[i] >> st.radius[i];
    st.id[i] = static_cast<std::uint32_t>(id);
  }
  std::getline(in, line);
  if (!in) throw std::runtime_error("lammps: flow.dump is cut short");
  return true;
}

}  // namespace

std::string lammps_missing() {
  if (!shell_ok("command -v lmp > /dev/null 2>&1")) return "no lmp on PATH (Debian: apt-get install lammps)";
  if (!shell_ok("lmp -h 2>/dev/null | grep -q python/invoke")) return "this lmp lacks the PYTHON package (fix python/invoke)";
  // lmp's embedded Python, which need not be the python3 on PATH.
  if (!shell_ok(std::string("printf 'python check here \"\"\"\\ndef check():\\n    import lammps, numpy\\n\"\"\"\\npython check invoke\\n' | ") +
                kLmp + " -log none -screen none > /dev/null 2>&1"))
    return "lmp's Python cannot import lammps and numpy (Debian: apt-get install python3-lammps python3-numpy)";
  return "";
}

std::string lammps_version(const std::string& dir) {
  std::ifstream in(std::filesystem::path(dir) / "lammps_runs" / "member_0000" / "flow.log");
  std::string line;
  std::getline(in, line);
  return line;
}

MemberResult run_lammps_member(const Scenario& s, int member, const std::string& folder_name) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const std::filesystem::path folder(folder_name);
  std::filesystem::create_directories(folder);
  const std::uint64_t seed = member_seed(s.ensemble.seed, member);
  Rng rng(seed);
  const GrainState filled = fill_silo(s, silo_geometry(s), rng);
  const LammpsDecks decks = lammps_decks(s, member, filled, splitmix64(seed));
  write_file_atomically((folder / "grains.data").string(), decks.data);
  write_file_atomically((folder / "settle.in").string(), decks.settle);
  write_file_atomically((folder / "flow.in").string(), decks.flow);
  write_file_atomically((folder / "reinsert.py").string(), decks.python);
  std::filesystem::remove(folder / "counts.txt");
  std::filesystem::remove(folder / "flow.dump");

  run_deck(folder, "settle.in", "settle.log");
  const std::vector<double> settled = tagged_line(folder / "settle.log", "silo-settled");
  run_deck(folder, "flow.in", "flow.log");

  MemberResult m;
  m.member = member;
  m.seed = seed;
  m.settle_steps = static_cast<long>(settled.at(0));
  m.settled_kinetic_energy = settled.at(1);
  const double dt = s.time.dt;
  const long every = s.time.sample_every;
  m.transient_steps = std::llround(s.time.transient / dt);
  const long snapshots = std::max(0L, static_cast<long>(std::llround(s.time.duration / (dt * static_cast<double>(every)))));
  m.sampling_steps = snapshots * every;

  // Discharged and reinserted since the opening, at the start and every interval of the window.
  std::map<long, std::pair<double, long>> counts;
  {
    std::ifstream in(folder / "counts.txt");
    long step = 0, reinserted = 0;
    for (double discharged = 0; in >> step >> discharged >> reinserted;) counts[step] = {discharged, reinserted};
  }
  auto discharged_at = [&](long step) {
    const auto it = counts.find(step);
    if (it != counts.end()) return it->second.first;
    if (step == 0) return 0.0;
    throw std::runtime_error("lammps: " + (folder / "counts.txt").string() + " has no count at step " + std::to_string(step));
  };
  m.reinserted = counts.empty() ? 0 : counts.rbegin()->second.second;

  const SiloGeometry g = silo_geometry(s);
  const OutletProfile profile(s, g);
  m.blocks.resize(kTimeBlocks);
  for (auto& b : m.blocks) b.resize(profile.bins().size());
  std::ifstream dump(folder / "flow.dump");
  if (!dump) throw std::runtime_error("lammps: no " + (folder / "flow.dump").string());
  GrainState st;
  long seen = 0;
  for (long step = 0; read_snapshot(dump, step, st);) {
    const long after = step - m.transient_steps;
    if (after <= 0 || after % every != 0) continue;
    const long j = after / every - 1;  // snapshot 0 is one interval into the window, as MemberRun's
    if (j >= snapshots) break;
    ProfileSums& block = m.blocks[static_cast<std::size_t>(j * kTimeBlocks / snapshots)];
    profile.sample(st, block);
    block.discharged += discharged_at(step) - discharged_at(step - every);
    block.duration += static_cast<double>(every) * dt;  // as MemberRun
    m.series_centre_vy.push_back(outlet_centre_vy(s, st));
    m.series_discharged.push_back(discharged_at(step) - discharged_at(step - every));
    ++seen;
  }
  if (seen != snapshots)
    throw std::runtime_error("lammps: " + (folder / "flow.dump").string() + " holds " + std::to_string(seen) + " of the " +
                             std::to_string(snapshots) + " snapshots of the sampling window");
  m.wall_seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return m;
}

EnsembleResult run_lammps_ensemble(const Scenario& s, const EnsembleOptions& opt) {
  if (const std::string why = lammps_missing(); !why.empty()) throw std::runtime_error("lammps: " + why);
  check_lammps_scenario(s);
  const int members = s.ensemble.members;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::optional<MemberResult>> done(static_cast<std::size_t>(members));
  EnsembleResult out;
  if (!opt.dir.empty())
    for (int k = 0; k < members; ++k)
      if ((done[static_cast<std::size_t>(k)] = finished_member(opt.dir, s, kLammpsBackend, k))) ++out.reused;
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex mutex;
  const std::string runs = (std::filesystem::path(opt.dir.empty() ? "." : opt.dir) / "lammps_runs").string();
  auto worker = [&](int) {
    for (int k; (k = next++) < members;) {
      if (done[static_cast<std::size_t>(k)] || (opt.stop && opt.stop->load())) continue;
      try {
        char name[32];
        std::snprintf(name, sizeof name, "member_%04d", k);
        MemberResult m = run_lammps_member(s, k, (std::filesystem::path(runs) / name).string());
        if (!opt.dir.empty())
          write_file_atomically(member_file(opt.dir, k), nlohmann::json{{"fingerprint", member_fingerprint(s, kLammpsBackend, k)},
                                                                        {"result", to_json(m)}}.dump() + "\n");
        std::lock_guard lock(mutex);
        console::progress("lammps: member %d done in %.0f s\n", k, m.wall_seconds);
        done[static_cast<std::size_t>(k)] = std::move(m);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
        next = members;  // start no more
      }
    }
  };
  std::vector<std::thread> pool = start_workers(members_at_once(opt.threads, members), worker);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  for (auto& r : done)
    if (r) out.members.push_back(std::move(*r));
  out.interrupted = static_cast<int>(out.members.size()) < members;
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace silo
