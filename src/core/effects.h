#pragma once
// The effects a scene simulates. Each is inferred from the parameters (friction 0 means no
// tangential force and hence no rotation; restitution 1 means no normal damping; ...) or stated
// in the scenario's "effects" section; a stated effect must agree with its parameters
// (src/sim/scenario_checks.cpp says why when it does not). The soft-sphere force loop is compiled
// for the active set (engine/), and summary.json lists what ran.

namespace silo {

struct Effects {
  bool gravity = true;         // g > 0
  bool normal_damping = true;  // the normal dashpot of Eq. (1): e_n < 1
  bool friction = true;        // the tangential force of Eq. (3): mu > 0, gamma_t > 0
  bool rotation = true;        // spins integrated (torques from the tangential force)
  bool polydispersity = true;  // unequal grains (otherwise one effective mass for every pair)
  bool walls = true;           // wall contacts
  bool outlet = true;          // silo: the outlet opens after settling (off: a closed silo)
  bool reinsertion = true;     // silo: grains below -h_e re-enter on top (off: they are removed)
  bool sampling = true;        // silo: the outlet profile is sampled
};

}  // namespace silo
