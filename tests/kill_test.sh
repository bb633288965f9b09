#!/bin/sh
# tests/kill_test.sh -- no lost work on a kill: a run with --checkpoint-every
# is killed with SIGKILL five times at random (seeded) moments, each time
# re-run with --resume DIR/checkpoint.bin in the same directory (no --force),
# and must end on the uninterrupted run's final_hash, thermo.tsv, final.xyz
# and manifest observables. Run by tests/run.sh with BUILD set.
# VL_KILL_SEED=N picks other moments (the seed is printed).
set -u
cd "$(dirname "$0")/.." || exit 2
BUILD=${BUILD:-build}
H="$BUILD/vlayer-headless"
[ -x "$H" ] || { echo "kill_test: $H not built"; exit 1; }
T=$(mktemp -d "${TMPDIR:-/tmp}/vlayer-kill-test.XXXXXX") || exit 2
pid=""
trap '[ -n "$pid" ] && kill -9 "$pid" 2>/dev/null; rm -rf "$T"' EXIT INT TERM

KILLS=5
SEED=${VL_KILL_SEED:-20261217}
# The default scene (~1,000 spheres) with observables from the first step:
# a few seconds of work on a loaded two-core machine.
STEPS=200000
EVERY=0.2 # --checkpoint-every [wall s]
# Kill delays are fractions of the uninterrupted wall time, drawn from
# [LO, LO + SPAN): five of them add up to less than the whole run, so every
# kill lands while the run is still going.
LO=0.04
SPAN=0.1
ARGS="presets/default.ini --set run.warmup=0 --steps $STEPS --checkpoint-every $EVERY --quiet"

failed=0
bad() { failed=$((failed + 1)); echo "FAIL: $1"; }
now() { date +%s.%N; }

t0=$(now)
# shellcheck disable=SC2086
"$H" $ARGS --out "$T/once" >"$T/once.log" 2>&1 || { echo "FAIL: the uninterrupted run failed: $(tail -n 3 "$T/once.log")"; exit 1; }
t1=$(now)
W=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')
want=$(sed -n 's/^final_hash //p' "$T/once.log")
echo "uninterrupted: $STEPS steps in $W s, final_hash $want; kill seed $SEED"

delays=$(awk -v s="$SEED" -v w="$W" -v n=$KILLS -v lo=$LO -v sp=$SPAN \
  'BEGIN { srand(s); for (i = 0; i < n; i++) printf "%.3f ", w * (lo + sp * rand()) }')
D="$T/killed"
hits=0
resumed_steps=""
i=0
for d in $delays; do
  i=$((i + 1))
  if [ -f "$D/checkpoint.bin" ]; then
    # shellcheck disable=SC2086
    "$H" $ARGS --out "$D" --resume "$D/checkpoint.bin" >"$T/run$i.log" 2>&1 &
  else
    # shellcheck disable=SC2086
    "$H" $ARGS --out "$D" >"$T/run$i.log" 2>&1 &
  fi
  pid=$!
  sleep "$d"
  if kill -0 "$pid" 2>/dev/null; then
    kill -9 "$pid"
    hits=$((hits + 1))
  fi
  wait "$pid" 2>/dev/null
  pid=""
  from=$(sed -n 's/^resumed from .* at step \([0-9]*\)$/\1/p' "$T/run$i.log")
  resumed_steps="$resumed_steps ${from:-0}"
  echo "kill $i after $d s: $(grep -c . "$T/run$i.log") log lines, started at step ${from:-0}"
done
[ "$hits" = "$KILLS" ] || bad "only $hits of $KILLS kills found the run still going (uninterrupted wall $W s)"
# shellcheck disable=SC2086
"$H" $ARGS --out "$D" --resume "$D/checkpoint.bin" >"$T/last.log" 2>&1 \
  || bad "the last resume failed: $(tail -n 3 "$T/last.log")"
from=$(sed -n 's/^resumed from .* at step \([0-9]*\)$/\1/p' "$T/last.log")
echo "last run from step ${from:-?}; steps at the starts:$resumed_steps"
got=$(sed -n 's/^final_hash //p' "$T/last.log")
[ -n "$got" ] && [ "$got" = "$want" ] || bad "final_hash after $KILLS kills '$got', uninterrupted '$want'"
# the kills must have cost work and the checkpoints saved some: later runs
# start beyond step 0 and never behind an earlier start
echo "$resumed_steps ${from:-0}" | awk '{ for (i = 2; i <= NF; i++) if ($i < $(i - 1)) exit 1; exit !($NF > 0) }' \
  || bad "the runs' start steps ($resumed_steps ${from:-0}) do not climb from 0: checkpoints were lost"
for f in thermo.tsv final.xyz; do
  cmp -s "$T/once/$f" "$D/$f" || bad "$f differs from the uninterrupted run's"
done
# manifest: the same but for what says how this process ran
strip() {
  grep -v -E '"(wall_s|loop_s|steps_this_process|rebuilds_this_process|particle_steps_per_s|resumed_from)"' "$1"
}
strip "$T/once/manifest.json" >"$T/m1"
strip "$D/manifest.json" >"$T/m2"
if ! cmp -s "$T/m1" "$T/m2"; then
  bad "manifest.json differs from the uninterrupted run's: $(diff "$T/m1" "$T/m2" | head -n 6)"
fi
grep -q '"samples": [1-9]' "$D/manifest.json" || bad "no observable samples: the comparison of observables says nothing"
[ -z "$(ls "$D" | grep -v -E '^(manifest.json|thermo.tsv|series.tsv|gr.tsv|final.xyz|checkpoint.bin|checkpoint.bin.tmp|manifest.json.tmp.[0-9]*)$')" ] \
  || bad "unexpected files in the run directory: $(ls "$D" | tr '\n' ' ')"
echo "$hits kills, final_hash $got (uninterrupted $want), $failed failed"
[ "$failed" = 0 ]
