#!/usr/bin/env bash
# Writes the man page silo(1) from the program's own --help, or checks that it is current:
#   docs/make_man_page.sh build/silo > packaging/silo.1
#   docs/make_man_page.sh build/silo --check packaging/silo.1     (a ctest)
set -euo pipefail
silo=$1
# roff: a leading dot or quote would be a request, a backslash an escape.
roff_text() { sed -e 's/\\/\\e/g' -e "s/^\\([.']\\)/\\\\\\&\\1/"; }
page() {
  local version
  version=$("$silo" --version | head -1 | cut -d' ' -f1)
  cat << HEAD
.TH SILO 1 "" "silo-dem $version" "User Commands"
.SH NAME
silo \\- soft-sphere DEM of granular discharge from a 2D silo
.SH SYNOPSIS
.B silo
.I SUBCOMMAND
[\\fIOPTIONS\\fR]
.SH DESCRIPTION
Polydisperse discs drain under gravity through a centric or eccentric outlet and are put back
on top; coarse-grained velocity and solid-fraction profiles at the outlet, ensemble error bars,
and the fits of Bhateja & Jain (2021). Everything is nondimensional in the mean grain diameter
d, the grain density rho and gravity g. Scenarios are JSON files; \\fBsilo keys\\fR lists every key.
The paper's scenarios and the demo are in /usr/share/silo-dem/scenarios, which \\fBsilo\\fR also
searches for a scenario named without a folder (\\fBsilo run demo.json\\fR).
.SH COMMANDS
.nf
HEAD
  "$silo" --help | roff_text
  echo ".fi"
  for cmd in run validate keys crosscheck movie verify sweep task reduce bench analyze plot export study; do
    echo ".SS silo $cmd"
    echo ".nf"
    "$silo" "$cmd" --help | roff_text
    echo ".fi"
  done
  cat << 'TAIL'
.SH EXIT STATUS
.TP
0
done
.TP
1
failed: I/O, or an internal error
.TP
2
bad input: the scenario, an option, the output folder (the message names the key or option and the reason)
.TP
3
numerically unstable: the message names the step, the grain and the cause; the last good state is kept
.TP
4
silo crosscheck: the two runs disagree
.TP
5
silo reduce: tasks are missing (it lists them)
.TP
6
silo crosscheck: too weak to tell
.TP
130, 143
interrupted by SIGINT or SIGTERM, after checkpointing: rerun to continue
.SH FILES
.TP
/usr/share/silo-dem/scenarios
the demo, the paper's configurations and sweeps, the hard cases
.TP
/usr/share/doc/silo-dem
README.md, the user guide, the results and scenario-key references, LICENSE, CITATION.cff
.SH SEE ALSO
/usr/share/doc/silo-dem/USER_GUIDE.md, /usr/share/doc/silo-dem/CLI.md
TAIL
}
if [[ ${2:-} == --check ]]; then
  diff -u "$3" <(page) && echo "ok: $3 is current"
else
  page
fi
