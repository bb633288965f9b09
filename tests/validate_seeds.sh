#!/bin/sh
# tests/validate_seeds.sh -- are the reported errors the scatter that
# independent runs show? `make validate` runs it as
#   BUILD=<build dir> sh tests/validate_seeds.sh
# VL_SEEDS independent seeds (default 12) of a driven scene (default
# presets/default.ini with VL_SET="large.volume_fraction=0.03": Fig. 3b's
# densities in its 96 mm box, 9 large spheres, a layer that does not
# segregate, so a run's averages are stationary; samples 10 ms apart) for
# VL_DURATION seconds (default 661: 660 s of samples after the preset's 1 s
# warmup, 65,536 samples: enough for the large spheres' configuration, tau
# about 2 s, to reach its plateau at blocks of 4096 samples, 16 of them;
# at 166 s half the seeds and at 481 s both seeds tried had none:
# docs/errors.md), run as
# VL_JOBS processes at a time (default 2). For T_s, T_L, P/T and G_LL at
# contact, z_i = (x_i - mean) / err_i over the seeds whose error is not
# flagged a lower bound must have a standard deviation in [0.7, 1.5] (for 12
# seeds and honest errors about 1.0 +- 0.2); a flagged error says it is too
# small, so it is not held to it. A quantity that fewer than 8 seeds resolve
# (the runs are too short for its plateau: 180-360 correlation times are
# needed, see docs/errors.md) is skipped, not passed, with the length it
# would need.
# Then one run far too short for its own estimate (VL_SHORT seconds, default
# 2) must flag the T_L, P/T and G_LL errors as lower bounds. VL_PRESET picks another
# scene, VL_SET adds --set overrides (space-separated key=value); VL_REUSE=1
# analyses the runs already in VL_OUT again.
# Exit 0 when every check holds; the last line is "N passed, N failed".
set -u
cd "$(dirname "$0")/.." || exit 2
BUILD=${BUILD:-build}
SEEDS=${VL_SEEDS:-12}
DURATION=${VL_DURATION:-661}
SHORT=${VL_SHORT:-2}
JOBS=${VL_JOBS:-2}
PRESET=${VL_PRESET:-presets/default.ini}
OUT=${VL_OUT:-$BUILD/validate}
OVERRIDES=${VL_SET-large.volume_fraction=0.03 measure.sample_every=1000}
SETS=""
for kv in $OVERRIDES; do SETS="$SETS --set $kv"; done
HL=$BUILD/vlayer-headless
[ -x "$HL" ] || { echo "validate_seeds: $HL missing (make first)"; exit 2; }
mkdir -p "$OUT"

# The seeds are the tasks of a sweep written here (the sweep tool's own
# checkpoints make the long runs resumable): run this again and finished
# seeds are kept, interrupted ones continue, and a longer VL_DURATION
# continues every seed from where it ended. A sweep of other settings (preset,
# VL_SET) is refused by the sweep tool: remove VL_OUT first.
SWEEP=$OUT/validate.ini
{
  echo "# tests/validate_seeds.sh's seeds (written by it; edits are replaced)"
  echo "[sweep]"
  echo "preset = $PRESET"
  echo "seeds = 1-$SEEDS"
  echo "duration = $DURATION"
  echo "out = $OUT"
  echo "[set]"
  for kv in $OVERRIDES; do echo "${kv%%=*} = ${kv#*=}"; done
} >"$SWEEP"

run_short() { # seed duration dir: one plain run, far too short for its estimate
  rm -rf "$3"
  # shellcheck disable=SC2086 # VL_SET splits into its overrides
  "$HL" "$PRESET" $SETS --set run.seed="$1" --duration "$2" --threads 1 --out "$3" --quiet \
    >"$3.log" 2>&1 || { echo "validate_seeds: the short run failed (see $3.log)"; return 1; }
}

# Runs of another build do not test this one: its binary's checksum is kept
# beside the runs, and runs of another are removed (VL_REUSE=1 analyses them
# as they are, and says so).
sum=$(cksum <"$HL")
# runs without a checksum beside them are of an unknown build: another one
if [ -d "$OUT/base" ] && { [ ! -f "$OUT/binary.cksum" ] || [ "$(cat "$OUT/binary.cksum")" != "$sum" ]; }; then
  if [ "${VL_REUSE:-0}" = 1 ]; then
    echo "validate_seeds: the runs in $OUT are of another build than $HL (VL_REUSE=1: analysed as they are)"
  else
    echo "validate_seeds: the runs in $OUT are of another build than $HL: removed, run again"
    rm -rf "$OUT/base" "$OUT/short" "$OUT"/task-*.log
  fi
fi
[ "${VL_REUSE:-0}" = 1 ] || echo "$sum" >"$OUT/binary.cksum"

t0=$(date +%s)
if [ "${VL_REUSE:-0}" != 1 ]; then
  # VL_JOBS tasks at a time; a task's exit status is in its log
  seq 0 $((SEEDS - 1)) | xargs -P "$JOBS" -I{} sh -c \
    '"$1" --sweep "$2" --task {} --threads 1 --checkpoint-every 300 --quiet >>"$3/task-{}.log" 2>&1 ||
     echo "validate_seeds: task {} failed (see $3/task-{}.log)"' sh "$HL" "$SWEEP" "$OUT"
  run_short 1001 "$SHORT" "$OUT/short" || true
fi
t1=$(date +%s)
echo "validate_seeds: $SEEDS seeds of $PRESET, $DURATION s each, $JOBS at a time: $((t1 - t0)) s wall"
# every seed must be a complete run of this sweep (its scene, its length,
# status ok): the sweep tool's summary says so, or names the task that is not
if ! "$HL" --sweep "$SWEEP" --aggregate >/dev/null 2>"$OUT/aggregate.log"; then
  echo "FAIL the seeds are not all complete runs of $SWEEP ($OUT/aggregate.log):"
  head -n 5 "$OUT/aggregate.log"
  echo "0 passed, 1 failed"
  exit 1
fi

python3 - "$OUT" "$SEEDS" <<'EOF'
import json, math, sys
out, seeds = sys.argv[1], int(sys.argv[2])
# every seed is complete (the --aggregate check above)
runs = [json.load(open(f"{out}/base/seed-{i}/manifest.json")) for i in range(1, seeds + 1)]
passed = failed = skipped = 0
def check(ok, what):
    global passed, failed
    print(("ok   " if ok else "FAIL ") + what)
    if ok: passed += 1
    else: failed += 1
RUNS_PER_TAU = 360  # a plateau may need up to this many correlation times (docs/errors.md)
Z_LO, Z_HI = 0.7, 1.5  # std of z over the seeds
MIN_RESOLVED = 8  # seeds with a plateau needed for the check (std of z then good to ~25 %)
for key in ["T_s", "T_L", "P_over_T", "G_LL_contact"]:
    x = [r[key] for r in runs]
    e = [r[key + "_err"] for r in runs]
    tau = [r[key + "_tau_s"] for r in runs]
    lb = [bool(r[key + "_err_lower_bound"]) for r in runs]
    flagged = sum(lb)
    if any(v is None for v in x + e):
        check(False, f"{key}: missing in a manifest")
        continue
    m = sum(x) / len(x)
    sd = math.sqrt(sum((v - m) ** 2 for v in x) / (len(x) - 1))
    z = [(v - m) / s if s > 0 else math.inf for v, s in zip(x, e)]  # an error of 0 is flagged
    zs_all = math.sqrt(sum(v * v for v in z) / (len(z) - 1))
    # a flagged error is a lower bound and says so: the check is on the
    # errors that claim to be right
    zr = [v for v, f in zip(z, lb) if not f]
    zs = math.sqrt(sum(v * v for v in zr) / (len(zr) - 1)) if len(zr) >= 2 else float("nan")
    mean_err = sum(e) / len(e)
    taus = [t for t in tau if t is not None]
    print(f"{key}: mean {m:.6g}, seed scatter {sd:.3g} ({100 * sd / abs(m):.2f} %), "
          f"mean reported err {mean_err:.3g} ({100 * mean_err / abs(m):.2f} %), "
          f"tau {min(taus):.3g}..{max(taus):.3g} s, {flagged} of {len(runs)} flagged lower bound, "
          f"std of z {zs_all:.3f} over all seeds")
    if len(runs) - flagged < MIN_RESOLVED:
        skipped += 1
        # the slowest time an average waits for: its own, or the large
        # spheres' configuration's (the floor, docs/errors.md)
        taus += [r["configuration_n_LL_tau_s"] for r in runs
                 if r.get("configuration_n_LL_tau_s") is not None]
        need = RUNS_PER_TAU * max(taus) if taus else float("nan")
        print(f"SKIP {key}: {flagged} of {len(runs)} seeds flag their error a lower bound, "
              f"fewer than {MIN_RESOLVED} have a plateau: the runs are too short for it; "
              f"tau >= {max(taus):.3g} s (its own or the configuration's) needs up to "
              f"{need:.0f} s of samples (VL_DURATION), or more if tau is longer")
        continue
    check(Z_LO <= zs <= Z_HI,
          f"{key}: std of z = {zs:.3f} over the {len(zr)} seeds with a plateau, in [{Z_LO}, {Z_HI}]")
try:
    s = json.load(open(f"{out}/short/manifest.json"))
except OSError as e:
    s = {"samples": 0}
    check(False, f"the short run has no manifest ({e.strerror})")
for key in ["T_L", "P_over_T", "G_LL_contact"]:
    check(s.get(key + "_err_lower_bound") is True,
          f"short run ({s['samples']} samples): {key}_err_lower_bound is {s.get(key + '_err_lower_bound')}")
if skipped:
    print(f"{skipped} skipped (too short for their plateau: not checked)")
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
EOF
