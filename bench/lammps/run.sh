#!/bin/sh
# run.sh -- LAMMPS on the parity scene (presets/lammps-parity.ini), the
# side-by-side row of make bench. Prints LAMMPS's particle-steps/s on one
# core (median of REPS runs) as its last line.
#
#   sh bench/lammps/run.sh                 3 runs
#   REPS=1 sh bench/lammps/run.sh          one run (3 periods: about 30 s here, 10.1 s a period)
#   WARM=1 TIMED=2 ...                     untimed and timed periods (79,760 steps each)
#   OUT=DIR ...                            keep start.data and the logs in DIR
#                                          (default: a temporary directory, removed)
#
# Each run: place.py writes the start (seed 4928459, the preset's), lmp runs
# in.parity: WARM periods untimed, then TIMED periods timed. Throughput =
# N * steps / the timed run's "Loop time" (LAMMPS's own clock). Needs the
# Debian packages lammps (lmp) and python3.
set -eu
HERE=$(cd "$(dirname "$0")" && pwd)
REPS=${REPS:-3}; WARM=${WARM:-1}; TIMED=${TIMED:-2}
SEED=4928459
command -v lmp >/dev/null 2>&1 || { echo "run.sh: lmp not found (Debian: apt-get install lammps)" >&2; exit 1; }
command -v python3 >/dev/null 2>&1 || { echo "run.sh: python3 not found" >&2; exit 1; }
if [ -n "${OUT:-}" ]; then
  mkdir -p "$OUT"
else
  OUT=$(mktemp -d)
  trap 'rm -rf "$OUT"' EXIT INT TERM
fi
python3 "$HERE/place.py" "$OUT/start.data" "$SEED"
export OMP_NUM_THREADS=1

# rate LOG: N * steps / seconds of the last "Loop time of S on P procs for STEPS steps with N atoms"
rate() { awk '/^Loop time of/ {t = $4; s = $9; n = $12} END {printf "%.6g\n", n * s / t}' "$1"; }
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2)}'; }

echo "# lammps: $(lmp -h | sed -n 's/^Large-scale.*Simulator - //p')"
echo "# machine: $(nproc --all) cores,$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
i=1
while [ "$i" -le "$REPS" ]; do
  log="$OUT/log.np1.$i"
  lmp -nocite -screen none -in "$HERE/in.parity" -var data "$OUT/start.data" \
      -var warm "$WARM" -var timed "$TIMED" -log "$log" >/dev/null
  echo "np1 run $i: $(grep '^Loop time' "$log" | tail -1)  ->  $(rate "$log") particle-steps/s"
  i=$((i + 1))
done
N=$(awk '/^Loop time of/ {n = $12} END {print n}' "$OUT/log.np1.1")
STEPS=$(awk '/^Loop time of/ {s = $9} END {print s}' "$OUT/log.np1.1")
echo "N=$N timed steps=$STEPS per run"
i=1
while [ "$i" -le "$REPS" ]; do rate "$OUT/log.np1.$i"; i=$((i + 1)); done >"$OUT/rates"
echo "$(median <"$OUT/rates") particle-steps/s (LAMMPS, 1 core, median of $REPS, N=$N)"
