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
  // The laws beyond the paper's (contact/contact_params.h), inferred from contact.* and walls.*
  // alone; listed in summary.json only when on, so a paper scene's files read as before.
  bool hertz = false;               // a Hertz (or DMT) normal force: its square root per contact
  bool adhesion = false;            // DMT's pull
  bool tangential_spring = false;   // spring or mindlin: a memory per contact
  bool rolling_resistance = false;  // rolling sds: a memory per contact and a rolling torque
  bool species = false;             // grains.species of different materials: each pair's law looked up
  bool contact_history() const { return tangential_spring || rolling_resistance; }
};

}  // namespace silo
