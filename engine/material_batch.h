#pragma once
// Scratch for the laws beyond the paper's over a run of listed pairs, as structure of arrays (as
// ContactBatch is for the paper's law): the touching pairs are found in a branch-free pass, their
// state and memory gathered, the law (contact/material_law.h, its composition a template
// argument) evaluated over contiguous arrays in a loop the compiler vectorises, and the memory
// and forces handed back in list order: the same arithmetic, so the same bits, as pair by pair.
// For a time step with rotation, the usual case; the others (an evaluation that does not advance
// the memory, grains that do not turn) go pair by pair. Species: each contact's parameters are
// gathered with its state, the law's arithmetic the same.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "contact/material_law.h"
#include "contact/vec2.h"
#include "engine/step_vectors.h"

namespace silo {

struct MaterialBatch {
  static constexpr std::size_t kSize = 128;  // listed pairs per batch: ~36 KiB
  std::size_t count = 0;                     // touching pairs found
  // Per touching pair, in list order:
  std::uint32_t pair[kSize];                 // index in the list
  double dx[kSize], dy[kSize], d2[kSize];    // r_j - r_i and its square
  double reach[kSize];                       // R_i + R_j
  double ux[kSize], uy[kSize];               // u_i - u_j
  double rw[kSize];                          // R_i w_i + R_j w_j
  double roll_rate[kSize];                   // w_i - w_j
  double mass[kSize], radius[kSize];         // effective mass and radius
  double slip_x[kSize], slip_y[kSize];       // the memory as seen from i, advanced in place
  double roll_x[kSize], roll_y[kSize];
  // Species: each pair's own law (the parameters material_force reads, and the damping factor).
  double stiffness[kSize], friction[kSize], tangential_damping_ratio[kSize], surface_energy[kSize];
  double tangential_stiffness[kSize], rolling_stiffness[kSize], rolling_damping[kSize], rolling_friction[kSize];
  double alpha[kSize];
  // ... and what the law gives (the engine's ContactOut):
  double fx[kSize], fy[kSize];               // F_n + F_t on i
  double arm[kSize];                         // n x F_t: each grain's torque is its radius times this
  double roll[kSize];                        // the rolling torque on i
  double overlap[kSize], normal[kSize], tangential[kSize], nx[kSize], ny[kSize], energy[kSize];
};

// One contact's parameters, read from the batch (MaterialLaw::force_of reads these names).
struct LaneParams {
  double stiffness, friction, tangential_damping_ratio, surface_energy;
  double tangential_stiffness, rolling_stiffness, rolling_damping, rolling_friction;
};

// kLanes: each contact's law from the batch's parameters (species); else `law`'s for all.
template <NormalModel N, TangentialModel T, RollingModel R, bool kLanes>
[[gnu::always_inline]] inline void material_law_body(const MaterialLaw& law, MaterialBatch& b) {
  const std::size_t count = b.count;
  const double dt = law.time_step();
  for (std::size_t k = 0; k < count; ++k) {
    const double dist = std::sqrt(b.d2[k]);
    const Vec2 nrm{b.dx[k] / dist, b.dy[k] / dist};
    const Vec2 u = Vec2{b.ux[k], b.uy[k]} + perp(b.rw[k], nrm);
    const PairState st{b.reach[k] - dist, nrm, u, b.roll_rate[k], b.mass[k], b.radius[k]};
    ContactMemory mem{{b.slip_x[k], b.slip_y[k]}, {b.roll_x[k], b.roll_y[k]}};
    MaterialForce f;
    double energy;
    if constexpr (kLanes) {
      const LaneParams q{b.stiffness[k], b.friction[k], b.tangential_damping_ratio[k], b.surface_energy[k],
                         b.tangential_stiffness[k], b.rolling_stiffness[k], b.rolling_damping[k], b.rolling_friction[k]};
      f = MaterialLaw::force_of<N, T, R>(q, b.alpha[k], dt, st, mem, true);
      energy = MaterialLaw::energy_of<N, T, R>(q, st.overlap, st.effective_radius, mem);
    } else {
      f = law.evaluate_as<N, T, R>(st, mem, true);
      energy = law.energy_as<N, T, R>(st.overlap, st.effective_radius, mem);
    }
    b.fx[k] = f.force.x, b.fy[k] = f.force.y;
    b.arm[k] = cross(nrm, f.tangential), b.roll[k] = f.rolling_torque;
    b.overlap[k] = st.overlap, b.normal[k] = f.normal, b.tangential[k] = dot(f.tangential, perp(1, nrm));
    b.nx[k] = nrm.x, b.ny[k] = nrm.y;
    b.energy[k] = energy;
    b.slip_x[k] = mem.slip.x, b.slip_y[k] = mem.slip.y, b.roll_x[k] = mem.roll.x, b.roll_y[k] = mem.roll.y;
  }
}

template <NormalModel N, TangentialModel T, RollingModel R, bool kLanes>
void material_law_sse2(const MaterialLaw& law, MaterialBatch& b) {
  material_law_body<N, T, R, kLanes>(law, b);
}

template <NormalModel N, TangentialModel T, RollingModel R, bool kLanes>
[[gnu::target("avx2")]] void material_law_avx2(const MaterialLaw& law, MaterialBatch& b) {
  material_law_body<N, T, R, kLanes>(law, b);
}

// The batch's contacts under `law` (kLanes: under each one's parameters in the batch), whose
// composition is N, T, R, for a step: the memory advances.
template <NormalModel N, TangentialModel T, RollingModel R, bool kLanes>
void evaluate_material_contacts(const MaterialLaw& law, MaterialBatch& b, StepVectors v) {
  if (v == StepVectors::avx2) material_law_avx2<N, T, R, kLanes>(law, b);
  else material_law_sse2<N, T, R, kLanes>(law, b);
}

}  // namespace silo
