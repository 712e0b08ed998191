#pragma once
// LAMMPS as an external reference: a scenario's members run by Debian's lmp from the decks of
// lammps_deck.h, their dumps sampled by the same Heaviside bins as a native member
// (OutletProfile), into the same MemberResult. silo crosscheck treats "lammps" as a backend.
//
// Each member runs in DIR/lammps_runs/member_NNNN (decks, logs, dump, counts.txt), and its
// result is written to DIR/members/member_NNNN.json with the fingerprint of backend "lammps",
// so a rerun reuses it.
#include <string>

#include "src/sim/ensemble.h"
#include "src/sim/scenario.h"

namespace silo {

inline constexpr const char* kLammpsBackend = "lammps";

// Why LAMMPS cannot run here ("" when it can): no lmp on PATH, or lmp without its PYTHON
// package, or no Python lammps module (Debian: apt-get install lammps python3-lammps).
std::string lammps_missing();

// The first line of a LAMMPS log of the ensemble in `dir` ("LAMMPS (29 Sep 2021 - Update 2)").
std::string lammps_version(const std::string& dir);

// One member, run in `folder` (created). Throws std::runtime_error with the tail of LAMMPS'
// log when lmp fails.
MemberResult run_lammps_member(const Scenario& s, int member, const std::string& folder);

// The ensemble, options.threads members at a time; finished members in options.dir are reused.
EnsembleResult run_lammps_ensemble(const Scenario& s, const EnsembleOptions& options);

}  // namespace silo
