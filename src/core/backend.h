#pragma once
// The backend interface: a backend owns the grains and advances the whole system in time.
// It is coarse on purpose (set up, change the walls, advance N steps, expose the state): no
// virtual call is made per grain or per pair. Both backends evaluate contacts with the shared
// law in contact/ and call the shared SceneEvents once per step.
#include <memory>
#include <string>
#include <vector>

#include "contact/linear_spring_dashpot.h"
#include "src/core/checkpoint.h"
#include "src/core/effects.h"
#include "src/core/grain_state.h"
#include "src/core/rigid_solver.h"
#include "src/core/scene_events.h"
#include "src/core/silo_geometry.h"  // WallSegment

namespace silo {

// Several species of different materials: grain ids [first_id[a], first_id[a + 1]) are species
// a's (the last runs to the end); a meets b with pair[a * n + b] and the walls with wall[a].
// Empty: every grain is of one material, `contact` and `walls`.
struct SpeciesLaws {
  std::vector<std::uint32_t> first_id;
  std::vector<ContactParams> pair, wall;
  bool empty() const { return first_id.empty(); }
};

struct BackendConfig {
  ContactParams contact;  // grain-grain
  ContactParams walls;    // grain-wall
  double gravity = 1;     // along -y
  double dt = 1e-4;
  Effects effects;        // what the force loop computes (all on: the general law)
  RigidSolverParams rigid;  // box2d_rigid only
  SpeciesLaws species = {};  // several materials (then the engine's material path)
};

// The deepest overlap a backend saw since it was last asked (run-time stability checks).
struct OverlapRecord {
  double overlap = 0;
  std::uint32_t grain = 0;
  long partner = -1;  // id of the other grain, or -1 for a wall
};

// The deeper of two records; equal overlaps go to the smaller (grain, partner), so a maximum over
// many contacts does not depend on the order they are visited in.
inline OverlapRecord deeper(const OverlapRecord& a, const OverlapRecord& b) {
  if (a.overlap != b.overlap) return a.overlap > b.overlap ? a : b;
  if (a.grain != b.grain) return a.grain < b.grain ? a : b;
  return a.partner <= b.partner ? a : b;
}

// One contact of a force evaluation, for trajectories (recording is off in production runs).
struct ContactRecord {
  std::uint32_t grain = 0;
  long partner = -1;  // id of the other grain, or -1 for a wall
  long wall = -1;     // index of the wall segment, or -1 for a grain
  double overlap = 0;
  double normal_force = 0;      // on `grain`, along -n (positive: repulsive)
  double tangential_force = 0;  // on `grain`, along t = z x n
  double nx = 0, ny = 0;        // unit normal from `grain` towards the partner
};

// Where a step's time goes (silo bench): seconds summed since phase timing was switched on.
struct PhaseTimes {
  double neighbour_search = 0;  // cell list (native) or Box2D's broadphase (box2d)
  double pair_forces = 0;       // grain-grain contact law
  double wall_forces = 0;       // grain-wall contact law
  double integration = 0;       // velocity-Verlet kicks and drift, reordering
  double scene_events = 0;      // reinsertion, discharge count, loss check
  double total() const { return neighbour_search + pair_forces + wall_forces + integration + scene_events; }
};

// Whether a sweep over the grains may take two steps: automatic (the backend decides), always,
// never (tests and benchmarks).
enum class SweepSteps { automatic, always, never };

struct SweepCounts {
  long two_step_sweeps = -1;   // sweeps that took two steps (-1: the backend never fuses steps)
  long two_steps_declined = -1;  // sweeps that could have taken two but took one
  std::vector<double> thread_pair_seconds;  // per thread of the force loop, on its pair blocks
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  // Replaces the walls (the outlet opens or closes); forces are re-evaluated at once.
  virtual void set_walls(const std::vector<WallSegment>& walls) = 0;
  // Advances `steps` time steps of dt; `events` (may be null) runs after each drift.
  virtual void advance(long steps) = 0;
  // The authoritative state. Writes are allowed between advance() calls (tests, setup).
  virtual GrainState& state() = 0;
  // Call after writing to state() so the backend refreshes what it derived from it.
  virtual void state_changed() = 0;
  virtual long steps_done() const = 0;
  // The largest overlap over every force evaluation since the last call; resets it.
  virtual OverlapRecord take_largest_overlap() = 0;
  // Energy stored in the springs at the last force evaluation: k delta^2 / 2 per contact (the
  // laws beyond the paper's: contact/material_law.h, MaterialLaw::energy).
  virtual double elastic_energy() const = 0;
  // While on, every force evaluation keeps its contacts (replacing the previous list).
  virtual void set_contact_recording(bool on) = 0;
  virtual const std::vector<ContactRecord>& recorded_contacts() const = 0;
  // Everything the next steps depend on (state, forces of the last evaluation, grid, step count),
  // so that load() after save() continues bit for bit. The walls are the caller's: set them first.
  virtual void save(CheckpointWriter& w) const = 0;
  virtual void load(CheckpointReader& r) = 0;
  // Overlap the solver leaves on purpose at rest, whatever the stiffness (a rigid solver's slop;
  // 0 for soft spheres, whose overlap is set by k_n). Relaxation criteria allow it.
  virtual double resting_overlap() const { return 0; }
  // Phase timing (a clock read between phases, off by default); backends without it report zeros.
  virtual void set_phase_timing(bool /*on*/) {}
  virtual PhaseTimes phase_times() const { return {}; }
  // Contacts, grain-grain and grain-wall, at the last force evaluation (-1: not known).
  virtual long contact_count() const { return -1; }
  virtual long wall_contact_count() const { return -1; }
  // Bytes this backend holds for its grains: state, forces, neighbour search.
  virtual std::size_t memory_bytes() const { return 0; }
  // Rebuilds of a neighbour list kept between steps, since the backend was made (-1: none kept).
  virtual long neighbour_rebuilds() const { return -1; }
  // Threads advance() may use inside this one system; the results are the same bits for any
  // count. Backends that do not thread ignore it.
  virtual void set_threads(int /*threads*/) {}
  // How many steps one sweep over the grains may take (a backend that fuses steps; the others
  // ignore it), and what its sweeps did: for silo bench. The same bits either way.
  virtual void set_sweep_steps(SweepSteps /*mode*/) {}
  virtual SweepCounts sweep_counts() const { return {}; }
};

}  // namespace silo
