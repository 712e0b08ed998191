#pragma once
// The native soft-sphere DEM: the reference backend.
//
// Data flow of one step (velocity-Verlet, "kick-drift-kick"):
//   v += a dt/2, w += alpha dt/2          half kick with the forces of the previous step
//   x += v dt                             drift
//   SceneEvents::after_drift              reinsertion, discharge count, loss check
//   cell list -> pair forces, wall forces contact law (contact/) at the new positions
//   v += a dt/2, w += alpha dt/2          second half kick
// The velocity-dependent forces (dashpots, Coulomb-capped tangential force) are evaluated with
// the half-step velocities v(t + dt/2), as LAMMPS and most DEM codes do: exact for the springs,
// first order in dt for the dissipative part (measured: tests/test_binary_collision.cpp).
//
// State is double precision and structure-of-arrays. Every 100 steps the grains are reordered
// along the cell list (row by row) so that neighbours sit close in memory; ids travel along.
#include <vector>

#include "contact/linear_spring_dashpot.h"
#include "native_backend/cell_list.h"
#include "src/backend.h"

namespace silo {

class NativeBackend final : public Backend {
 public:
  NativeBackend(GrainState initial, const BackendConfig& config, const std::vector<WallSegment>& walls,
                SceneEvents* events);

  std::string name() const override { return "native"; }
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

  // Forces of the last evaluation (tests).
  const std::vector<double>& force_x() const { return fx_; }
  const std::vector<double>& force_y() const { return fy_; }

 private:
  void compute_forces() { record_ ? compute_forces_impl<true>() : compute_forces_impl<false>(); }
  template <bool kRecord>
  void compute_forces_impl();
  void reorder_by_cell();
  void refresh_derived();

  GrainState s_;
  BackendConfig cfg_;
  LinearSpringDashpot grain_law_;
  LinearSpringDashpot wall_law_;
  std::vector<WallSegment> walls_;
  SceneEvents* events_;

  std::vector<double> fx_, fy_, torque_;
  std::vector<double> inv_mass_, inv_inertia_;
  std::vector<double> scratch_;            // reordering buffers, kept to avoid allocation
  std::vector<std::uint32_t> scratch_id_;
  CellList cells_;
  double cell_size_ = 1;
  double x_min_ = 0, x_max_ = 0;
  long steps_ = 0;
  OverlapRecord deepest_;
  double elastic_energy_ = 0;
  bool record_ = false;
  std::vector<ContactRecord> contacts_;
};

}  // namespace silo
