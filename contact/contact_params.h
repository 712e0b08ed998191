#pragma once
// The parameters of one material pair's contact law (grain-grain, or grain-wall), in the units
// of the scene (d, rho, g). The defaults are the paper's law (Sec. II, Eqs. 1-4): a linear
// spring-dashpot, a tangential dashpot capped by Coulomb, no rolling resistance. The other
// sub-models (contact/material_law.h composes them, as LAMMPS' pair granular does) switch on
// only when a scene names them; then the engine takes its history-keeping force path.
#include <cstdint>

namespace silo {

enum class NormalModel : std::uint8_t {
  linear,  // F_n = k_n delta (the paper's Eq. 1)
  hertz,   // F_n = k_n sqrt(R_e delta) delta (contact/hertz.h)
  dmt,     // Hertz with a constant adhesive pull 4 pi w R_e (contact/hertz.h)
};
enum class TangentialModel : std::uint8_t {
  dashpot,  // F_t = -min(mu |F_n|, gamma_t |u_t|) t (the paper's Eq. 3): no spring, no history
  spring,   // Cundall-Strack: a spring k_t on the accumulated tangential displacement, and a dashpot
  mindlin,  // the spring with k_t a (a = sqrt(R_e delta), the contact radius): Mindlin's no-slip stiffness
};
enum class RollingModel : std::uint8_t {
  none,  // no rolling resistance
  sds,   // a rolling spring-dashpot-slider (LAMMPS' rolling sds)
};

struct ContactParams {
  double stiffness = 1e6;               // k_n (linear: force per overlap; hertz, dmt: F = k_n sqrt(R_e delta) delta)
  double restitution = 0.9;             // e_n, in (0, 1]: sets the normal damping (contact/restitution_damping.h)
  double friction = 0.4;                // mu_p
  double tangential_damping_ratio = 1;  // gamma_t / gamma_n (the paper: 1)
  // Beyond the paper's law:
  NormalModel normal = NormalModel::linear;
  double surface_energy = 0;            // w of dmt: the pull-off force 4 pi w R_e
  TangentialModel tangential = TangentialModel::dashpot;
  double tangential_stiffness = 0;      // k_t of spring; of mindlin, the factor of a (8 G_eff)
  RollingModel rolling = RollingModel::none;
  double rolling_stiffness = 0;         // k_r: rolling force per rolling displacement
  double rolling_damping = 0;           // gamma_r: rolling force per rolling velocity
  double rolling_friction = 0;          // mu_r: the rolling force is capped by mu_r |F_n|

  // The paper's law exactly: the engine's fast path, whose bits the golden test pins.
  bool paper_law() const {
    return normal == NormalModel::linear && tangential == TangentialModel::dashpot && rolling == RollingModel::none;
  }
  // A spring whose stretch must be remembered from one step to the next.
  bool keeps_history() const { return tangential != TangentialModel::dashpot || rolling != RollingModel::none; }
};

inline const char* name_of(NormalModel m) {
  switch (m) {
    case NormalModel::linear: return "linear";
    case NormalModel::hertz: return "hertz";
    case NormalModel::dmt: return "dmt";
  }
  return "?";
}
inline const char* name_of(TangentialModel m) {
  switch (m) {
    case TangentialModel::dashpot: return "dashpot";
    case TangentialModel::spring: return "spring";
    case TangentialModel::mindlin: return "mindlin";
  }
  return "?";
}
inline const char* name_of(RollingModel m) { return m == RollingModel::none ? "none" : "sds"; }

}  // namespace silo
