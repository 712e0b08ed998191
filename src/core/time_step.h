#pragma once
// How large dt may be, for the paper's contact law under kick-drift-kick velocity Verlet.
//
// Stability. One contact is a damped oscillator x'' = -w^2 x - 2 zeta w x' (w^2 = k_n / m_e,
// zeta = -ln e_n / sqrt(pi^2 + ln^2 e_n) from Eq. 4). With the dashpot fed the half-step
// velocity, one step maps (x, dt v) by [[1, 1], [-a^2, 1 - a^2 - 2 zeta a]], a = w dt, whose
// eigenvalues stay inside the unit circle iff a^2 + 4 zeta a < 4, i.e.
//     w dt < 2 (sqrt(1 + zeta^2) - zeta)          (2 without damping, ~1 at e_n = 0.05).
// In a packing the highest mode is faster than one contact: for the hexagonal packing of equal
// discs (coordination 6) w_max^2 = 6 k / m = 3 w_pair^2, and the modal damping grows with it,
// so the bound uses w -> sqrt(3) w and zeta -> sqrt(3) zeta. The tangential dashpot of Eq. (3)
// relaxes the sliding velocity at rate lambda = gamma_t (1/m_i + 1/m_j + R_i^2/I_i + R_j^2/I_j)
// = 3 gamma_t / m_e for discs; explicit in velocity, it needs dt < 2 / lambda, and a packing
// spinning as a whole relaxes 4x faster than one pair. (The Coulomb cap bounds what the tangential
// overshoot can do, but at high friction the cap is far away.) dt at or above the bound is refused.
//
// Accuracy. The dissipative part is first order in dt: the restitution that comes out differs
// from the input by a worst case (over the phase of the contact onset) that falls as 1/steps per
// contact (measured, docs/USER_GUIDE.md, "Time step"). Below kMinStepsPerContact steps per contact a warning
// is given.
#include <algorithm>
#include <string>

#include "contact/linear_spring_dashpot.h"
#include "contact/material_law.h"

namespace silo {

// Limits of a trustworthy integration, checked on the scenario and again while it runs.
inline constexpr double kMaxOverlapFraction = 0.25;  // of the smallest radius: the run stops
inline constexpr double kMaxStepTravel = 0.1;        // of the smallest radius per step (scenario check)

inline constexpr double kMinStepsPerContact = 15;  // accuracy bound: dt <= t_c / 15
inline constexpr double kPackingModeFactor = 1.7320508075688772;  // sqrt(3): hexagonal packing
inline constexpr double kPackingSpinFactor = 4;  // uniform spin of the hexagonal packing

struct TimeStepBounds {
  double contact_duration_pair = 0;  // t_c of the two lightest grains
  double contact_duration_wall = 0;  // t_c of the lightest grain against a wall
  double stability = 0;              // dt must stay below this
  std::string stability_limited_by;  // which term sets it, for messages
  double accuracy = 0;               // min(t_c) / kMinStepsPerContact

  double shortest_contact() const { return std::min(contact_duration_pair, contact_duration_wall); }
};

// Damping ratio zeta of Eq. (4) for a restitution coefficient.
double damping_ratio(double restitution);

// Bound of one isolated contact (no packing factor): w dt < 2 (sqrt(1 + zeta^2) - zeta).
double isolated_contact_stability_bound(const ContactParams& p, double effective_mass);

// What the laws beyond the paper's need to bound dt. A Hertz contact stiffens as it is pressed
// (dF/d delta = 1.5 k_n sqrt(R_e delta)): its bound is taken at the deepest overlap the scene can
// reach, the larger of an impact at the scene's largest speed (contact/hertz.h) and the static
// overlap under its largest load. The tangential and rolling springs oscillate on the discs'
// translation and spin together: w_t^2 = k_t (1/m_i + 1/m_j + R_i^2/I_i + R_j^2/I_j) = 3 k_t / m_e
// for equal discs, w_r^2 = k_r R_e^2 (1/I_i + 1/I_j); both in a packing as the normal mode.
struct SceneReach {
  double smallest_radius = 0.5;  // of a grain
  double largest_speed = 0;      // of an impact
  double largest_load = 0;       // the largest static force one contact may carry
};

// The bounds for grains no lighter than `lightest_mass`, grain-grain law `grain`, wall law `wall`.
// `reach` is read only by the laws beyond the paper's.
TimeStepBounds time_step_bounds(const ContactParams& grain, const ContactParams& wall, double lightest_mass,
                                const SceneReach& reach = {});

}  // namespace silo
