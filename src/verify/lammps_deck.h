#pragma once
// A silo scenario's member as LAMMPS input (the external reference of silo crosscheck
// --backends native,lammps): text only, written and run by lammps_reference.h.
//
// The model, term by term against contact/linear_spring_dashpot.h:
//  - normal: pair_style granular hooke k_n with Tsuji's damping form, gamma_n = c sqrt(k_n m_e)
//    per pair, which is Eq. (4)'s form; LAMMPS maps its input through Tsuji's polynomial P, so
//    the deck gives the input e' with P(e') = c (tsuji_input_for). e_n = 1: no dashpot;
//  - tangential: linear_nohistory, gamma_t = ratio x gamma_n, capped at mu |F_n| (Eq. 3, no spring);
//    the one difference: LAMMPS turns it into a pair's torques with the arm R_i - delta/2, the
//    paper's law with R_i (walls: R_i in both), a relative delta/2R, below 1e-3 here;
//  - beyond the paper's law: hertz k_n with the same Tsuji form (gamma_n = alpha sqrt(k_n a m_e)),
//    tangential linear_history k_t or mindlin k_t (times a), rolling sds k_r gamma_r mu_r: the
//    same words as contact/material_law.h's sub-models, checked pair by pair by
//    tests/lammps_reproduces_material_laws.sh. dmt is refused (LAMMPS' takes E and mixes its own);
//  - discs: atom_style sphere in 2D, m = rho pi r^2 (set density/disc), fix nve/sphere disc;
//  - walls: fix wall/gran/region with the wall law, one block per side wall and per piece of the
//    base (0.05 d thick, corners at the outlet's corners), the base closed by a lid for settling;
//  - filling: the native member's grains (the same lattice, radii and velocities);
//  - settling: fix halt on the mean kinetic energy per grain every 1000 steps, as MemberRun;
//  - reinsertion below -h_e and the count of grains through y = 0: reinsert.py every
//    events_every() steps (fix python/invoke; a call costs several steps of this silo's force
//    loop), the rule of src/core/scene_events.h from its own random stream. A grain below -h_e
//    falls on for at most 9 more steps (~0.01 d) before it re-enters; the count is net, so
//    it misses nothing.
// Two decks, one `run` each: Debian's 2021 LAMMPS carries a wrong tangential state for
// fix wall/gran/region across a second run command.
#include <cstdint>
#include <string>

#include "src/core/grain_state.h"
#include "src/sim/scenario.h"

namespace silo {

// Tsuji's polynomial, as LAMMPS evaluates it for `damping tsuji`.
double tsuji_polynomial(double e);
// The input e' in [0, 1] for which LAMMPS' Tsuji damping is ours: P(e') = alpha(e), Eq. (4)'s
// 2 |ln e| / sqrt(pi^2 + ln^2 e) for the linear law, the exact Hertz-Tsuji factor for Hertz
// (contact/restitution_damping.h). Throws ScenarioError naming `key` where P cannot reach it.
double tsuji_input_for(double restitution, const std::string& key, NormalModel normal = NormalModel::linear);

// What of a scenario the decks cannot express, as a ScenarioError naming the key.
void check_lammps_scenario(const Scenario& s);

struct LammpsDecks {
  std::string data;      // grains.data: the filled silo
  std::string settle;    // settle.in: closed outlet until settled; writes settled.data
  std::string flow;      // flow.in: open outlet, transient and sampling; dumps flow.dump
  std::string python;    // reinsert.py: reinsertion and the discharge count (counts.txt)
};

// The decks of one member, from its filled grains (fill_silo with the member's seed).
LammpsDecks lammps_decks(const Scenario& s, int member, const GrainState& filled, std::uint64_t seed);

// Steps between reinsert.py's calls: 10, or the largest of 5, 2, 1 that divides
// time.sample_every, so that a call falls on every sampling step.
int events_every(const Scenario& s);

// The outlet band that flow.in dumps: the union of the profile bins' windows in y.
struct DumpBand {
  double y_lo = 0, y_hi = 0;
};
DumpBand dump_band(const Scenario& s);

}  // namespace silo
