#!/bin/sh
# tests/slurm_test.sh -- a sweep on a real Slurm: brings up a single-node
# Slurm (tests/slurm-single-node.sh), submits the --slurm script of a small
# sweep (2 points x 2 seeds), signals one array task mid-run with
# `scancel --signal=TERM` (it writes a checkpoint and stops), requeues it
# (`scontrol requeue`; it continues from the checkpoint), and checks that
# --aggregate gives byte for byte the summary of a GNU parallel run of the
# same file (`parallel --joblog ... --resume-failed`). If Slurm or GNU
# parallel is not there or Slurm cannot start, it says why and FAILS: it is
# never skipped. Every daemon it started is stopped at the end.
# Run by tests/run.sh with BUILD set.
set -u
cd "$(dirname "$0")/.." || exit 2
BUILD=${BUILD:-build}
H="$BUILD/vlayer-headless"
[ -x "$H" ] || { echo "FAIL: $H not built"; exit 1; }
command -v parallel >/dev/null 2>&1 || { echo "FAIL: GNU parallel not installed (sh .ci/install-deps parallel)"; exit 1; }
T=$(mktemp -d "${TMPDIR:-/tmp}/vlayer-slurm-test.XXXXXX") || exit 2
S="$T/slurm"
trap 'sh tests/slurm-single-node.sh stop "$S"; rm -rf "$T"' EXIT INT TERM

# Each task: the default scene for this many steps, a few seconds on two
# loaded cores, long enough to be caught running.
STEPS=120000
WAIT_S=600   # longest wait for the array [s]

failed=0
bad() { failed=$((failed + 1)); echo "FAIL: $1"; }

if ! sh tests/slurm-single-node.sh start "$S"; then
  echo "FAIL: a single-node Slurm could not be started on this machine (the reason is above)"
  exit 1
fi
. "$S/env"
echo "slurm up: $(sinfo -h -o '%P %T %c cpus %N')"

F="$T/small.ini"
cat >"$F" <<EOF
[sweep]
preset = presets/default.ini
seeds = 1-2
steps = $STEPS
out = $T/by-slurm

[vary]
drive.gamma = 3.0, 3.5

[set]
run.warmup = 0
EOF
"$H" --sweep "$F" --slurm --checkpoint-every 0.5 >"$T/job.sh" || { echo "FAIL: --slurm failed"; exit 1; }
J=$(sbatch --parsable "$T/job.sh") || { echo "FAIL: sbatch refused the script: $(cat "$T/job.sh")"; exit 1; }
echo "submitted array job $J"

state() { squeue -h -j "$1" -o %T 2>/dev/null | head -n 1; }
# wait_gone JOB: until squeue no longer lists it (finished), or WAIT_S.
wait_gone() {
  t=0
  while [ -n "$(squeue -h -j "$1" -o %i 2>/dev/null)" ]; do
    [ $t -ge $((WAIT_S * 2)) ] && { bad "job $1 still queued after $WAIT_S s: $(squeue -j "$1")"; return 1; }
    sleep 0.5
    t=$((t + 1))
  done
}

# the victim: task 1 (drive.gamma=3.0, seed 2), once it has started
V="$T/by-slurm/drive.gamma=3.0/seed-2"
t=0
while ! { [ "$(state "${J}_1")" = RUNNING ] && [ -f "$V/checkpoint.bin" ]; }; do
  [ $t -ge $((WAIT_S * 10)) ] && { bad "task 1 never ran: $(squeue -j "$J")"; break; }
  sleep 0.1
  t=$((t + 1))
done
sleep 1
# scancel may exit nonzero after delivering the signal ("Job/step already
# completing": the task stops within a moment of it); what counts is below.
scancel --signal=TERM "${J}_1" 2>"$T/scancel.err" || echo "scancel: exit $?: $(tail -n 1 "$T/scancel.err")"
wait_gone "$J"
LOG="$T/by-slurm/slurm/${J}_1.log"
if [ -f "$V/manifest.json" ]; then
  bad "task 1 finished before the signal reached it: the test caught nothing (raise STEPS)"
elif ! grep -q "interrupted by signal 15" "$LOG" 2>/dev/null || [ ! -f "$V/checkpoint.bin" ]; then
  bad "task 1 did not stop on TERM with a checkpoint: $(tail -n 5 "$LOG" 2>/dev/null)"
fi
echo "task 1 after TERM: $(scontrol show job "${J}_1" | grep -o 'JobState=[A-Z]*') $(grep -o 'at step [0-9]*' "$LOG" | head -n 1)"
scontrol requeue "${J}_1" || bad "scontrol requeue ${J}_1 refused"
# a requeued job waits two minutes before it may start again: now
scontrol update JobId="${J}_1" StartTime=now || bad "scontrol update StartTime=now refused"
wait_gone "$J"
grep -q "continuing from its checkpoint" "$LOG" || bad "the requeued task 1 did not continue from its checkpoint: $(tail -n 5 "$LOG")"
grep -q '"resumed_from": "' "$V/manifest.json" 2>/dev/null || bad "task 1's manifest does not say it was resumed"
"$H" --sweep "$F" --aggregate || bad "--aggregate of the Slurm run: exit $?"

# the same file with GNU parallel, into another directory
"$H" --sweep "$F" --list --out "$T/by-parallel" | cut -f1 \
  | parallel --will-cite --joblog "$T/parallel.joblog" --resume-failed -j 2 \
      "$H" --sweep "$F" --task {} --out "$T/by-parallel" --quiet >"$T/parallel.log" 2>&1 \
  || bad "GNU parallel run failed: $(tail -n 5 "$T/parallel.log")"
n=$(awk 'NR > 1 && $7 == 0' "$T/parallel.joblog" | wc -l)
[ "$n" = 4 ] || bad "the parallel joblog has $n tasks with exit 0, expected 4"
"$H" --sweep "$F" --aggregate --out "$T/by-parallel" || bad "--aggregate of the parallel run: exit $?"
for f in summary.tsv summary.json; do
  if cmp -s "$T/by-slurm/$f" "$T/by-parallel/$f"; then :
  else bad "$f of Slurm and of GNU parallel differ: $(diff "$T/by-slurm/$f" "$T/by-parallel/$f" | head -n 4)"; fi
done
grep -c "" "$T/by-slurm/summary.tsv" >/dev/null && echo "summary ($(grep -vc '^#' "$T/by-slurm/summary.tsv") points):" \
  && cut -d' ' -f1-3 "$T/by-slurm/summary.tsv" | tail -n 2
echo "slurm_test: $failed failed"
[ "$failed" = 0 ]
