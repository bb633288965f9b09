#!/bin/sh
# tests/trajectory_test.sh -- vlayer's extended-XYZ files read by ASE itself
# (Debian python3-ase; `make test` installs it through .ci/install-deps):
# a --dump-every trajectory frame by frame (counts, cell, pbc, the kind
# column, the last frame against final.xyz, a middle frame against a second
# run stopped there), and the TUI's snapshot key. Without ASE the test fails
# and says so: it is not skipped. Run by tests/run.sh with BUILD set.
set -u
cd "$(dirname "$0")/.." || exit 2
SRC=$(pwd)
BUILD=${BUILD:-build}
case $BUILD in /*) ;; *) BUILD=$SRC/$BUILD ;; esac
H=$BUILD/vlayer-headless
V=$BUILD/vlayer
[ -x "$H" ] && [ -x "$V" ] || { echo "trajectory_test: $H or $V not built"; exit 1; }
T=$(mktemp -d "${TMPDIR:-/tmp}/vlayer-trajectory-test.XXXXXX") || exit 2
trap 'rm -rf "$T"' EXIT INT TERM

# the python3 that has ASE: $VL_PYTHON, else the first python3 on PATH that
# imports it (python3-ase is installed for the system's python3, which a
# python3 earlier on PATH may not be)
PY=${VL_PYTHON:-}
if [ -z "$PY" ]; then
  IFS_SAVE=$IFS; IFS=:
  for d in $PATH; do
    [ -x "$d/python3" ] && "$d/python3" -c 'import ase.io' 2>/dev/null && { PY=$d/python3; break; }
  done
  IFS=$IFS_SAVE
fi
if [ -z "$PY" ]; then
  echo "trajectory_test: FAIL: no python3 on PATH imports ase (install python3-ase: sh .ci/install-deps python3-ase)"
  exit 1
fi

# ~1,000 spheres, a frame every 200 steps to step 600; a second run to step 400
P="presets/default.ini --set run.warmup=0"
"$H" $P --steps 600 --dump-every 200 --out "$T/run" --quiet >"$T/run.log" 2>&1 &&
  "$H" $P --steps 400 --out "$T/mid" --quiet >"$T/mid.log" 2>&1 ||
  { echo "trajectory_test: FAIL: the runs failed: $(tail -n 3 "$T/run.log" "$T/mid.log")"; exit 1; }

# the TUI's snapshot key (w) in a terminal script(1) gives it, then q; found
# through $VLAYER_DATA from the empty directory the snapshot is written to
mkdir -p "$T/tui" && cd "$T/tui" || exit 2
(sleep 1; printf 'w'; sleep 1; printf 'q') |
  VLAYER_DATA=$SRC TERM=xterm timeout 120 script -qec "$V default --max-frames 100000" /dev/null \
  >"$T/tui.out" 2>&1
rc=$?
cd "$SRC" || exit 2
SNAP=$(ls "$T"/tui/vlayer-*.xyz 2>/dev/null | head -n 1)
if [ "$rc" != 0 ] || [ -z "$SNAP" ]; then
  echo "trajectory_test: FAIL: the TUI wrote no snapshot (exit $rc): $(tail -c 300 "$T/tui.out")"
  exit 1
fi

"$PY" tests/xyz_ase.py "$T/run/trajectory.xyz" "$T/run/final.xyz" "$T/mid/final.xyz" 400 "$SNAP" \
  976 0.096 0.096 0.0092 200 600 ||
  { echo "trajectory_test: FAIL: ASE check above"; exit 1; }
echo "trajectory_test: ok"
