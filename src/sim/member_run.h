#pragma once
// One member of an ensemble (the paper's "data set"), as a resumable state machine.
//
// Phases: [relaxing] -> settling -> transient -> sampling -> done.
//  - relaxing, only when the filling overlaps (filling.lattice_spacing < 1): speeds are capped at
//    filling.relax_speed until the deepest overlap is no deeper than an impact at that speed
//    makes (delta < v sqrt(m_max / k));
//  - settling with the outlet closed until the mean kinetic energy per grain drops below
//    filling.settled_kinetic_energy (or filling.max_settle_time);
//  - the outlet opens: time.transient, then sampling every time.sample_every steps for
//    time.duration, into kTimeBlocks blocks;
//  - jam: once the outlet is open, no grain through it for time.jam_after ends the member,
//    recorded as jammed with the time of the last discharge;
//  - with clogging.avalanches > 0 the outlet opens onto the clogging protocol instead of the
//    transient and the sampling (phase Avalanches, src/sim/clogging.h): each clog is recorded
//    with its arch and broken by a pulse, until that many avalanches or clogging.max_time.
// With RunControl::settled_dir, the state at the end of settling is saved there and a member of
// another configuration with the same settled fingerprint starts from it (silo sweep); since the
// soft-sphere state saves and loads bit for bit, the result is the one it would compute itself.
// Steps are taken in fixed chunks counted from the start of each phase. The stability monitor
// runs between chunks, and checkpoints are taken there, so a member stopped and resumed at any
// chunk boundary takes exactly the steps an uninterrupted one takes: same result, bit for bit.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "src/core/backend.h"
#include "src/sim/clogging.h"
#include "src/sim/coarse_graining.h"
#include "src/sim/outlet_profile.h"
#include "src/sim/scenario.h"
#include "src/core/scene_events.h"
#include "src/sim/stability_monitor.h"
#include "src/sim/vtk_output.h"

namespace silo {

inline constexpr int kTimeBlocks = 10;  // blocks of the sampling window, for one-member errors
inline constexpr long kSeriesBlock = 10;  // snapshots per point of a finished member's series

struct MemberResult {
  int member = 0;
  std::uint64_t seed = 0;
  long relax_steps = 0, settle_steps = 0, transient_steps = 0, sampling_steps = 0;
  double settled_kinetic_energy = 0;  // mean per grain when the outlet opened
  long reinserted = 0;                // during transient and sampling
  long lost = 0;                      // over the whole run (a run with a loss stops: 0 or 1)
  bool jammed = false;
  double jam_time = 0;                // when jammed: time after the outlet opened of the last discharge
  bool drained = false;               // no reinsertion: every grain has left; the member ended
  long removed = 0;                   // no reinsertion: grains that left and were removed
  double wall_seconds = 0;            // summed over the pieces of a resumed run
  bool settled_shared = false;        // relaxing and settling were loaded from a shared settled state
  std::vector<ProfileSums> blocks;    // kTimeBlocks consecutive pieces of the sampling window
  FieldSums field;                    // the 2D field over the whole sampling window (empty: off)
  // The mean v_y of the grains over the outlet's centre half (|xhat| <= 1/2, one bin high), and the
  // grains discharged, in points of series_every snapshots (a member's running result has one
  // snapshot a point; a finished one kSeriesBlock: the mean, and the sum); for autocorrelation
  // times and stationarity, compact enough to ship a study's members.
  long series_every = 1;
  std::vector<double> series_centre_vy, series_discharged;
  // The same during the transient, every transient_series_every steps (one chunk), from the
  // outlet's opening: the data that decides whether the sampling window is in steady state.
  long transient_series_every = 0;
  std::vector<double> transient_centre_vy, transient_discharged;
  // The clogging protocol's record: every avalanche a clog ended, and the grains of the one
  // clogging.max_time cut short (-1: none was cut).
  std::vector<Avalanche> avalanches;
  long avalanche_censored = -1;
  std::vector<double> last_clog_grains;  // x, y, r near the outlet at the last recorded clog (a picture)

  long total_steps() const { return relax_steps + settle_steps + transient_steps + sampling_steps; }
  long computed_steps() const { return settled_shared ? transient_steps + sampling_steps : total_steps(); }
  ProfileSums total() const;
};

nlohmann::json to_json(const MemberResult& m);
MemberResult member_result_from_json(const nlohmann::json& j);

// A silo filled from `seed`, outlet closed, ready to advance: what every run starts from.
struct SiloSetup {
  SiloGeometry geometry;
  std::unique_ptr<SceneEvents> events;  // the backend holds a pointer to it
  std::unique_ptr<Backend> backend;
};
SiloSetup make_silo(const Scenario& s, const std::string& backend, std::uint64_t seed);

// The silo of the scenario around given grains (silo bench: a cached flowing state), the
// outlet closed or open; `seed` is the member seed, as for make_silo.
SiloSetup silo_around(const Scenario& s, const std::string& backend, std::uint64_t seed, GrainState grains,
                      bool outlet_closed);

// The 2D field's grid: bins of width w tiling the silo between its walls, from y = 0 to
// sampling.field_top (no bins when that is 0).
FieldGrid field_grid(const Scenario& s);

// The mean v_y of the grains over the outlet's centre half (|xhat| <= 1/2), one bin high: a
// member's series, for autocorrelation times and stationarity.
double outlet_centre_vy(const Scenario& s, const GrainState& st);

// What a checkpoint or a finished member's file must match: scenario, backend, member, and the
// physics and sampling versions (src/core/physics_version.h), not the program's commit.
std::string member_fingerprint(const Scenario& s, const std::string& backend, int member);

// A member's result as its checkpoint at `path` holds it (what it had done when it was saved),
// read without building the silo; std::runtime_error when the file is not this member's.
MemberResult checkpointed_result(const Scenario& s, const std::string& backend, int member, const std::string& path);

// What a shared settled silo must match: the scenario without what only matters once the outlet
// opens (the outlet, the transient, the sampling), backend, member, physics version. The closed silo is
// the same for every outlet, so the configurations of a sweep settle each member once.
std::string settled_fingerprint(const Scenario& s, const std::string& backend, int member);

// Where a member's settled silo is shared inside `settled_dir`: named by its fingerprint, so
// sweeps of different fillings can share one folder.
std::string settled_file(const std::string& settled_dir, const Scenario& s, const std::string& backend, int member);

// How a member is driven: where it writes, when it checkpoints, when it must stop.
struct RunControl {
  std::string checkpoint_path;           // "" : no checkpoints
  std::string failure_path;              // "" : the last good state is not written on failure
  double checkpoint_minutes = 10;        // wall-clock cadence (0: off)
  long checkpoint_steps = 0;             // step cadence (0: off)
  const std::atomic<bool>* stop = nullptr;  // when set: checkpoint and return at the next chunk
  std::atomic<long>* particle_steps = nullptr;  // progress counter
  std::string settled_dir;               // "" : off; else the settled silo is shared through this folder
  bool until_settled = false;            // stop once the settled silo is in settled_dir (a sweep's settle task)
  bool until_flowing = false;            // stop when the transient is over and sampling would begin (silo bench)
  bool until_outlet_open = false;        // stop when the outlet has just opened (stepping from Python)
  long stop_at_step = -1;                // stop at the first chunk boundary at or past this step (-1: off)
  bool record_contacts = false;          // every force evaluation records its contacts (the same bits)
  std::string dump_dir;                  // "" : no VTK snapshots (src/sim/vtk_output.h)
  long dump_every = 0;                   // steps between snapshots
  int threads = 1;                       // threads inside the member; the results are the same bits for any count
};

class MemberRun {
 public:
  // Numbered as checkpoints store them: a new phase goes at the end.
  enum class Phase : int { Relaxing = 0, Settling, Transient, Sampling, Done, Avalanches };

  MemberRun(const Scenario& s, const std::string& backend, int member);

  // Continues from a checkpoint written by save_checkpoint() for the same scenario and member.
  void load_checkpoint(const std::string& path);
  void save_checkpoint(const std::string& path) const;

  // Runs to the end, or to where control says (until_*, stop_at_step) (true), or until
  // control.stop is set (false, after a checkpoint).
  // Throws InstabilityError after writing the last good state to control.failure_path.
  bool run(const RunControl& control);

  Phase phase() const { return phase_; }
  const MemberResult& result() const { return res_; }
  Backend& backend() { return *silo_.backend; }
  const SiloGeometry& geometry() const { return silo_.geometry; }

  std::string fingerprint() const { return member_fingerprint(s_, backend_name_, res_.member); }

 private:
  long advance_chunk();
  void advance_steps(long k);  // the backend's advance, with the snapshots that fall inside
  void dump_snapshot();
  void dump_walls();
  void open_outlet();
  void check_for_clog();  // the clogging protocol, between chunks
  bool outlet_is_open() const;
  bool load_settled(const std::string& path);  // false: no usable file (it is then computed)
  void save_settled(const std::string& path) const;
  void end_relaxation_if_relaxed();
  void finish();

  const Scenario s_;  // a copy: a run may outlive the scenario it was made from
  std::string backend_name_;
  SiloSetup silo_;
  OutletProfile profile_;
  FieldSampler field_;
  StabilityMonitor monitor_;
  MemberResult res_;
  Phase phase_ = Phase::Settling;
  long snapshots_ = 0, snapshots_total_ = 0;
  long outlet_open_step_ = 0, last_discharge_step_ = 0, discharged_seen_ = 0;
  long steps_since_check_ = 0;
  // The clogging protocol: where the running avalanche began, and the pulses since the last clog.
  long avalanche_start_step_ = 0, discharged_at_start_ = 0;
  int pulses_ = 0;
  std::unique_ptr<VtkDump> dump_;
  long dump_every_ = 0;
  std::string settled_path_;  // where the settled state is shared ("" : not shared)
  bool from_settled_ = false;
  bool keep_recording_ = false;  // RunControl::record_contacts: what recording returns to after a snapshot or a clog
};

}  // namespace silo
