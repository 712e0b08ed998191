#pragma once
// The soft-sphere DEM engine that both soft-sphere backends share, templated on the pair finder:
// native_backend/ instantiates it with the Verlet list, box2d_backend/ with Box2D's broadphase.
//
// Data flow of one step (velocity-Verlet, "kick-drift-kick"):
//   v += a dt/2, w += alpha dt/2          half kick with the forces of the previous step
//   x += v dt                             drift
//   SceneEvents::after_drift              reinsertion, discharge count, loss check
//   cell list -> pair forces, wall forces contact law (contact/) at the new positions
//   v += a dt/2, w += alpha dt/2          second half kick
// Within one advance() the second half kick of a step, the first of the next and its drift are
// one pass over the grains (the same arithmetic per grain as three passes). With a Verlet list
// that pass is fused into the force loop: a grain whose listed pairs are all done meets its walls,
// is kicked, drifted, tested by the scene and for the list's displacement, while still in cache
// (complete, find_runs); one sweep over memory per step instead of five, the same bits.
// In a large silo on one thread a sweep may take two steps (set_two_steps): a second wave of
// pairs, for the next step, follows the grains the first wave completed a block or two behind,
// still in cache; where the first step ends needing a new list or the scene's handling, the
// second wave's grains are put back and the sweep ends after one step. The same bits (tested).
// The velocity-dependent forces (dashpots, Coulomb-capped tangential force) are evaluated with
// the half-step velocities v(t + dt/2), as LAMMPS and most DEM codes do: exact for the springs,
// first order in dt for the dissipative part (measured: tests/test_binary_collision.cpp).
//
// With set_threads(T > 1) the loops over grains and pairs are cut among T threads so that every
// sum is taken in the order one thread takes it: results are the same bits for any T (tested).
//
// State is double precision and structure-of-arrays. Every 100 steps the grains are reordered
// along the cell list (row by row) so that neighbours sit close in memory; ids travel along.
// A pair finder that keeps pairs between steps (the Verlet list) is told when the grains were
// reordered or moved from outside (invalidate), and saves what rebuilds it exactly (save/load).
#include <array>
#include <chrono>
#include <utility>
#include <vector>

#include "contact/linear_spring_dashpot.h"
#include "contact/material_law.h"
#include "engine/contact_batch.h"
#include "engine/contact_history.h"
#include "engine/contact_kernels.h"
#include "src/core/backend.h"
#include "src/core/scene_events.h"

namespace silo {

template <class PairFinder>
class SoftSphereBackend final : public Backend {
 public:
  SoftSphereBackend(GrainState initial, const BackendConfig& config, const std::vector<WallSegment>& walls,
                SceneEvents* events);

  std::string name() const override { return PairFinder::kName; }
  void set_walls(const std::vector<WallSegment>& walls) override;
  void advance(long steps) override;
  GrainState& state() override { return s_; }
  void state_changed() override;
  long steps_done() const override { return steps_; }
  OverlapRecord take_largest_overlap() override;
  double elastic_energy() const override { return elastic_energy_; }
  void set_contact_recording(bool on) override { record_ = on; }
  const std::vector<ContactRecord>& recorded_contacts() const override { return contacts_; }
  void save(CheckpointWriter& w) const override;
  void load(CheckpointReader& r) override;

  void set_phase_timing(bool on) override { timing_ = on, times_ = {}; }
  PhaseTimes phase_times() const override { return times_; }
  long contact_count() const override { return pair_contacts_ + wall_contacts_; }
  long wall_contact_count() const override { return wall_contacts_; }
  std::size_t memory_bytes() const override;
  void set_threads(int threads) override;
  long neighbour_rebuilds() const override;

  // Two steps per sweep over memory (compute_forces_impl): on one thread, above kTwoStepsFrom
  // grains (automatic), or always or never (tests and benchmarks). The same bits either way.
  using TwoSteps = SweepSteps;
  void set_two_steps(TwoSteps mode) { two_steps_mode_ = mode; }
  void set_sweep_steps(SweepSteps mode) override { two_steps_mode_ = mode; }
  SweepCounts sweep_counts() const override;
  long two_step_sweeps() const { return two_step_sweeps_; }    // sweeps that took both steps
  // Sweeps that could have taken two steps but took one: their first step might have ended
  // needing a new list or a grain moved by the scene (first_step_needs_nothing).
  long two_steps_declined() const { return two_steps_declined_; }
  // The largest ratio, over the sweeps that took two steps, of the first step's farthest drift
  // to the bound it was taken on: at most 1 (tests).
  double two_step_drift_ratio() const { return two_step_drift_ratio_; }
  // The seconds each thread of the force loop spent on its pair blocks (and the grains it
  // completed with them), summed since the backend was made: the threads' balance (bench).
  // Empty where the loop never ran on threads.
  std::vector<double> thread_pair_seconds() const {
    std::vector<double> out;
    for (const ThreadClock& c : thread_busy_) out.push_back(c.total);
    return out;
  }
  // Late grains (find_runs) the first waves of two-step sweeps completed, summed (tests).
  long two_step_late_grains() const { return two_step_late_grains_; }
  // The cell numbering's strips, in cells (CellList::set_strip): tests give a small silo several.
  void set_cell_strip(int cells) {
    if constexpr (requires { cells_.set_strip(cells); }) cells_.set_strip(cells);
  }

  // Torques of the last evaluation; empty when rotation is off (tests).
  const std::vector<double>& torque() const { return torque_; }
  const std::vector<double>& force_x() const { return fx_; }
  const std::vector<double>& force_y() const { return fy_; }
  const PairFinder& pair_finder() const { return cells_; }

 private:
  using ForceLoop = void (SoftSphereBackend::*)();
  template <std::size_t... I>
  static constexpr std::array<ForceLoop, sizeof...(I)> force_loops(std::index_sequence<I...>);
  // One indirect call per step into the loop of the active effects. kick: advance()'s fused step,
  // in which each grain completes its step as soon as its forces are complete (complete, in the
  // loop): see advance_impl.
  // step: the evaluation of a time step (the history-keeping laws advance their springs), not a
  // re-evaluation after the grains or walls were changed from outside.
  void compute_forces(bool kick = false, bool step = false);
  // The laws beyond the paper's (engine/material_forces.h), with their contact history.
  void compute_material_forces(bool advance);
  void rename_wall_history(const std::vector<WallSegment>& before);
  template <bool kDamping, bool kFriction, bool kRotation, bool kPoly, bool kRecord, bool kKick>
  void compute_forces_impl();
  // Its stages (soft_sphere_backend_impl.h), each over one evaluation's ForceStep.
  template <bool kDamping, bool kFriction, bool kRotation, bool kPoly, bool kRecord, bool kKick>
  struct ForceStep;
  struct ThreadShare {  // one thread's share of a threaded evaluation
    std::size_t me = 0, team = 1;  // this thread, and the team's size
    std::size_t g0 = 0, g1 = 0;    // its grains [g0, g1), whose forces it zeroes and whose straddlers it sums
    std::size_t b0 = 0, b1 = 0;    // its pair blocks [b0, b1)
    bool balanced = false;         // the team is as large as the cut (block_cut_)
  };
  template <class S> void find_listed(S& st);
  template <class S> void serial_schedule(S& st);
  template <class S> bool plan_second_wave(const S& st);
  template <class S> void serial_waves(S& st, OverlapRecord& deepest);
  template <class S> void threaded_schedule(S& st);
  template <class S> void find_owners(const S& st, const ThreadShare& t, std::size_t nb);
  template <class S> void find_shared(const S& st, const ThreadShare& t);
  template <class S> void thread_pairs(S& st, const ThreadShare& t, long& wall_contacts, OverlapRecord& wall_deepest);
  template <class S> void sum_straddlers(S& st, const ThreadShare& t, long& wall_contacts, OverlapRecord& wall_deepest);
  template <class S>
  void listed_walls_of(const S& st, std::size_t i0, std::size_t i1, long& contacts, OverlapRecord& deepest, double* delta2,
                       std::size_t& hint);
  template <class S>
  void complete_grains(S& st, std::size_t i0, std::size_t i1, std::size_t me, long& contacts, OverlapRecord& deepest, int wave = 0);
  template <class F>
  void for_each_grain_near_wall(std::size_t k, F&& f) const;
  void find_wall_candidates();
  struct Run {
    std::uint32_t begin, end, after;
  };
  template <class Ours, class Waits>
  void find_runs(std::vector<Run>& runs, std::vector<std::uint32_t>& late, std::size_t n, std::uint32_t first_pair, Ours ours,
                 Waits waits);
  template <bool kGravity, bool kRotation>
  void advance_impl(long steps);
  void reorder_by_cell();
  void lap(double& phase);  // with phase timing on: adds the time since the last lap to `phase`
  void refresh_derived();

  GrainState s_;
  BackendConfig cfg_;
  // A law beyond the paper's on either contact (ContactParams::paper_law): compute_material_forces.
  bool material_law_ = false;
  MaterialLaw grain_law_, wall_law_;
  // Several species of different materials (BackendConfig::species): each pair's law, and each
  // species' against the walls, looked up by the grains' ids.
  std::size_t species_count_ = 0;
  std::vector<MaterialLaw> species_laws_, species_wall_laws_;
  std::vector<std::uint8_t> species_of_id_;
  ContactHistory pair_history_, wall_history_;
  struct ContactOut {  // one listed contact's forces (compute_material_forces; overlap 0: none)
    double fx, fy, arm, roll, overlap, normal, tangential, nx, ny, energy;
    static ContactOut of(const MaterialForce& f, Vec2 n, double overlap, double energy) {
      return {f.force.x, f.force.y, cross(n, f.tangential), f.rolling_torque, overlap, f.normal, dot(f.tangential, perp(1, n)),
              n.x, n.y, energy};
    }
  };
  std::vector<ContactOut> contact_out_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> material_pairs_;  // a finder's pairs, where it lists none
  std::vector<std::uint64_t> history_keys_;
  ContactParams grain_params_;
  ContactParams wall_params_;
  struct Uniform {              // equal grains (effects.polydispersity off)
    double reach = 0, pair_mass = 0, wall_mass = 0;
  } uniform_;
  std::vector<WallSegment> walls_;
  SceneEvents* events_;

  std::vector<double> fx_, fy_, torque_;
  std::vector<double> inv_mass_, inv_inertia_;
  std::vector<double> scratch_;            // reordering buffers, kept to avoid allocation
  std::vector<std::uint32_t> scratch_id_;
  PairFinder cells_;  // candidate pairs
  double cell_size_ = 1;
  double x_min_ = 0, x_max_ = 0;
  long steps_ = 0;
  OverlapRecord deepest_;
  double elastic_energy_ = 0;
  bool record_ = false;
  std::vector<ContactRecord> contacts_;
  long pair_contacts_ = 0, wall_contacts_ = 0;
  // Threads (src/core/parallel_for.h, compute_forces_impl): each thread computes a range of pair
  // blocks (block_cut_), sums the grains it owns in place (and completes them, in the fused
  // step), and leaves the pairs of grains that straddle two ranges in slots (pair_fx_...),
  // summed afterwards in list order.
  static constexpr std::size_t kPairBlock = 1024;  // a listing pair finder puts its edge pairs in these blocks (kEdgeBlock)
  static constexpr std::size_t kMaxPieces = 254;  // threads that share one force loop (254, 255: marks)
  static constexpr std::size_t kGrainBlock = 256;  // grains per block: the threads' grain ranges, and (no list) the walls' energy sum
  static constexpr std::uint8_t kStraddles = 255, kNoPairs = 254;  // owner_ of a grain no thread owns, of one without pairs
  struct PairBlock {
    long contacts = 0;
    double overlap2 = 0;
    OverlapRecord deepest;
  };
  int threads_ = 1;
  std::vector<double> pair_fx_, pair_fy_, pair_torque_;
  std::vector<PairBlock> blocks_;
  std::vector<PairBlock> thread_walls_;  // contacts and deepest overlap of each thread's walls
  std::vector<double> wall_blocks_;      // without a list (Box2D): the walls' delta^2 per block of grains
  std::vector<std::uint8_t> owner_;      // the thread that sums each grain's pair forces
  std::vector<std::vector<std::uint32_t>> straddlers_;  // per thread: its grains owned by none
  // Per thread: straddler s's pairs are straddler_pairs_[straddler_start_[s] ..
  // straddler_start_[s + 1]), in list order, each the pair's index with kSecond set when the
  // grain is the pair's second.
  std::vector<std::vector<std::uint32_t>> straddler_start_, straddler_pairs_, straddler_cursor_;
  static constexpr std::uint32_t kSecond = 0x80000000u;
  std::vector<std::vector<std::uint32_t>> shared_pairs_;  // per thread: its pairs with a grain it does not own
  std::vector<std::size_t> block_cut_;  // thread k computes the pair blocks [cut[k], cut[k + 1])
  static constexpr double kContactCost = 6;
  // The cut's feedback (engine/block_cut.h): the seconds each thread spent on its pair
  // blocks since the last cut (one cache line each), and the cost model's weight of those
  // blocks. Their ratio, each thread's pace, corrects the model at the next cut.
  struct alignas(64) ThreadClock {
    double busy = 0;   // since the last cut
    double total = 0;  // since the backend was made
  };
  std::vector<ThreadClock> thread_busy_;
  std::vector<double> thread_weight_;
  std::vector<ContactBatch> batches_ = std::vector<ContactBatch>(1);  // scratch of each thread's force loop
  std::vector<double> listed_gamma_;     // gamma_n per listed pair (polydisperse grains)
  long gamma_rebuild_ = -1;              // the list rebuild listed_gamma_ was found for
  long owner_rebuild_ = -1;              // the list rebuild and team size owner_ was found for
  std::size_t owner_team_ = 0;
  // The grains near each wall, found once per rebuild of the Verlet list, in grain order then wall
  // order, and each candidate's delta^2 of the last evaluation (the walls' elastic energy).
  std::vector<std::uint32_t> wall_grain_, wall_index_;
  std::vector<double> wall_delta2_;
  std::vector<double> wall_gamma_;  // gamma_n of each candidate's contact (polydisperse grains)
  long wall_rebuild_ = -1;
  // The fused step (advance_impl): each thread's runs of grains (find_runs), [begin, end) waiting
  // for the thread's pairs below `after`.
  static constexpr std::size_t kRunLength = 256;      // grains per run at most
  static constexpr std::uint32_t kLateRun = 0xffffffffu;  // `after` of a late grain's run (threads: after all their pairs)
  static constexpr std::uint32_t kLatePairs = 4096;   // a grain waiting longer is out of place
  static constexpr std::size_t kPrefetchFrom = 1 << 16;  // grains: above this, prefetch (complete)
  std::vector<std::vector<Run>> runs_;
  std::vector<Run> serial_runs_;            // on one thread
  std::vector<std::uint32_t> serial_late_;  // its late grains, in grain order
  // On one thread a late grain completes as soon as its last pair is done, not after all the
  // pairs: (1 + its last pair, grain), by the first.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> serial_late_order_;
  long runs_rebuild_ = -1;                  // the list rebuild serial_runs_ was found for
  std::vector<std::vector<std::uint32_t>> late_;  // scratch of find_runs, per thread
  bool forces_zeroed_ = false;                  // the last fused step left every force zero
  int known_moved_ = -1;                        // the fused step's displacement check, for build()
  std::vector<std::vector<std::size_t>> found_;  // per thread: the grains the scene must handle
  std::vector<std::size_t> found_all_;
  std::vector<char> moved_;                      // per thread: a grain moved more than skin / 2
  struct alignas(64) Farthest {                  // a cache line each: written at every run
    double distance = 0;
    double displaced = 0;                        // no grain farther from where the list was built
    SceneEvents::Extremes extremes;              // the scene's test's, of the slot's grains
  };
  std::vector<Farthest> farthest_;               // per slot: the farthest a grain drifted this step, and more
  struct alignas(64) WallCursor {                // a cache line each
    std::size_t c = 0;
  };
  std::vector<WallCursor> wall_cursor_;          // per slot: where the last run's wall candidates ended
  double last_farthest_ = 0;                     // the last fused step's
  // Two steps per sweep (compute_forces_impl, serial loop): a second wave of pairs, for the next
  // step, follows a block or two behind the grains the first wave completed, while they are
  // still in cache. Only where the first step is known, before the sweep, to end needing neither
  // a new list nor a grain moved by the scene (first_step_needs_nothing, from step_end_; the
  // scene's counts of the first step are taken at the sweep's end): nothing is ever put back.
  // Grains: below this the grains stay in cache between steps and a second wave only costs
  // (docs/PERFORMANCE.md).
  static constexpr std::size_t kTwoStepsFrom = 1 << 18;
  // What the last step left, for the next sweep's choice (first_step_needs_nothing).
  struct StepEnd {
    bool valid = false;              // a fused step's, on the grains as they are now
    long rebuild = -1;               // the list `displaced` is measured against
    double displaced = 0;            // no grain farther than this from where that list was built
    SceneEvents::Extremes extremes;  // of every grain
  } step_end_;
  // The grains the scene found in the first step of a sweep that takes two, as that step left
  // them: the scene handles them at the sweep's end.
  struct FoundState {
    std::size_t i;
    double x, y, vx, vy;
  };
  std::vector<FoundState> first_found_;
  bool keep_first_found_ = false;
  bool first_step_needs_nothing(double pair_stiffness, double wall_stiffness, double pair_gamma_max, double wall_gamma_max);
  double drift_bound_ = 0, two_step_drift_ratio_ = 0;  // the bound first_step_needs_nothing took
  double mass_min_ = 0, mass_max_ = 0, radius_min_ = 0, radius_max_ = 0;  // refresh_derived
  std::uint32_t walls_per_grain_ = 0;  // the most wall candidates of one grain (find_wall_candidates)
  std::vector<std::uint64_t> wall_keys_, wall_keys_merged_;  // find_wall_candidates' (grain, wall) keys
  std::vector<std::size_t> wall_key_runs_, wall_key_runs_next_;  // ... and where their sorted runs begin
  TwoSteps two_steps_mode_ = TwoSteps::automatic;
  bool two_steps_ = false;             // this sweep may take two steps (advance_impl)
  bool second_done_ = false;           // ... and took the second
  double unchecked_ = 0;               // second wave: the farthest drift of a run it did not check
  std::vector<double> second_wall_delta2_;      // the second wave's wall_delta2_
  std::vector<std::uint32_t> block_need_;       // per pair block: 1 + the largest grain of its pairs, but the late ones
  std::vector<std::uint32_t> block_late_;       // ... and the most pairs the first wave must have done for its late grains
  long need_rebuild_ = -1;                      // the list rebuild block_need_ was found for
  bool second_wave_pays_ = true;                // no block names a grain kSecondWaveReach beyond its first
  static constexpr std::uint32_t kSecondWaveReach = 4096;  // grains: several rows of the widest strip (CellList::kStrip cells)
  long two_step_sweeps_ = 0, two_steps_declined_ = 0, two_step_late_grains_ = 0;
  bool timing_ = false;
  PhaseTimes times_;
  std::chrono::steady_clock::time_point lap_;
};

}  // namespace silo
