#!/usr/bin/env bash
# Builds the Debian package from a configured build folder, installs it with apt (as root) and
# runs the installed silo: its version and a tiny scenario, from a folder outside the tree, and the
# installed Python module with Debian's python3. The
# package is removed again at the end. CI runs it after the tests.
#   packaging/test_deb.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
[[ $(id -u) -eq 0 ]] || { echo "test_deb: run as root (apt-get install)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$build" && cpack -G DEB -B "$work/pkg" > "$work/cpack.log") || { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/pkg/silo-dem_*.deb)
echo "[test_deb] $(basename "$deb"): $(dpkg-deb -f "$deb" Depends)"
chmod 755 "$work" "$work/pkg" && chmod 644 "$deb"  # apt's sandbox user must read it
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$deb" > "$work/apt.log" 2>&1 || { cat "$work/apt.log"; exit 1; }
trap 'DEBIAN_FRONTEND=noninteractive apt-get remove -y -qq silo-dem > /dev/null 2>&1; rm -rf "$work"' EXIT
[[ $(command -v silo) == /usr/bin/silo ]] || { echo "test_deb: silo is not /usr/bin/silo" >&2; exit 1; }
silo --version
# The man page and the docs where Debian keeps them.
[[ -s /usr/share/man/man1/silo.1 ]] || { echo "test_deb: no /usr/share/man/man1/silo.1" >&2; exit 1; }
if command -v man > /dev/null; then
  MANPAGER=cat MANWIDTH=100 man silo 2> /dev/null | grep -q "silo crosscheck" || { echo "test_deb: man silo shows no subcommands" >&2; exit 1; }
fi
for f in README.md LICENSE CITATION.cff USER_GUIDE.md CLI.md RESULTS.md; do
  [[ -s /usr/share/doc/silo-dem/$f ]] || { echo "test_deb: no /usr/share/doc/silo-dem/$f" >&2; exit 1; }
done
echo "[test_deb] man silo and /usr/share/doc/silo-dem are installed"
cd "$work"
silo run demo.json --set grains.count=200 --set silo.width=12 --set silo.outlet.width=4 --set time.transient=0.5 \
  --set time.duration=0.5 --set ensemble.members=1 --set filling.max_settle_time=1 --out tiny --quiet
[[ -s tiny/profile.csv ]] || { echo "test_deb: the installed silo wrote no profile" >&2; exit 1; }
echo "[test_deb] installed silo ran scenarios/demo.json from /usr/share/silo-dem: $(wc -l < tiny/profile.csv) profile rows"
version=$(/usr/bin/python3 -c "import silo_dem; print(silo_dem.__version__)") || { echo "test_deb: python3 cannot import silo_dem" >&2; exit 1; }
where=$(/usr/bin/python3 -c "import silo_dem, os; print(os.path.dirname(silo_dem.__file__))")
[[ $where == /usr/lib/python3/dist-packages/silo_dem ]] || { echo "test_deb: silo_dem imported from $where" >&2; exit 1; }
/usr/bin/python3 -c "
import silo_dem
r = silo_dem.load('tiny')
assert len(r.profile['vy']) > 0
s = silo_dem.Scenario.load('demo.json')  # the installed one, found by name
assert s.origin == '/usr/share/silo-dem/scenarios/demo.json' and s.to_dict()['grains']['count'] == 2000
" || { echo "test_deb: the installed silo_dem cannot read the installed silo's results" >&2; exit 1; }
echo "[test_deb] python3 imports silo_dem $version from $where and reads the run above"
