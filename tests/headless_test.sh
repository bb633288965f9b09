#!/bin/sh
# tests/headless_test.sh -- vlayer-headless end to end: bad input (exit 2,
# a message naming the problem, no output left), outputs that parse as
# documented, same seed -> same hash and results, SIGINT -> checkpoint ->
# --resume reaching the uninterrupted hash, replay of a recording (and its
# divergence caught), --help. Run by tests/run.sh with BUILD set.
# Prints one line per failed check and a closing "N checks, N failed".
set -u
cd "$(dirname "$0")/.." || exit 2
BUILD=${BUILD:-build}
H="$BUILD/vlayer-headless"
if [ ! -x "$H" ]; then
  echo "headless_test: $H not built"
  exit 1
fi
T=$(mktemp -d "${TMPDIR:-/tmp}/vlayer-headless-test.XXXXXX") || exit 2
trap 'rm -rf "$T"' EXIT INT TERM

. tests/checks.sh

# A short run of the default scene: ~1,000 spheres, 3,000 steps.
STEPS=3000
# warmup 0: the short runs sample observables from the first step
P="presets/default.ini --set run.warmup=0"

# ------------------------------------------------------------- bad input
# expect_bad NAME NEEDLE ARGS...: exit 2, stderr names NEEDLE, $T/out-NAME absent.
expect_bad() {
  name=$1
  needle=$2
  shift 2
  out="$T/out-$name"
  "$H" "$@" --quiet >"$T/stdout" 2>"$T/stderr"
  rc=$?
  if [ "$rc" != 2 ]; then
    bad "bad input '$name': exit $rc, expected 2 (stderr: $(head -c 300 "$T/stderr"))"
    return
  fi
  if ! grep -qi -- "$needle" "$T/stderr"; then
    bad "bad input '$name': message does not name the problem ('$needle'): $(head -c 300 "$T/stderr")"
    return
  fi
  if [ -e "$out" ]; then
    bad "bad input '$name': left output in $out"
    return
  fi
  ok
}

printf '[box]\nlx = 0.1\nwidth = 3\n' >"$T/unknown-key.ini"
printf '[boxes]\nlx = 0.1\n' >"$T/unknown-section.ini"
printf '[large]\nradius = four\n' >"$T/nan.ini"
printf '[large]\nradius = -4 mm\n' >"$T/negative.ini"
printf '[large]\nradius = 4 Hz\n' >"$T/unit.ini"
printf '[run]\ncycles = 10\nduration = 1 s\n' >"$T/conflict.ini"
printf '[contact]\ntangential = sticky\n' >"$T/enum.ini"
printf '[box]\nlx 0.1\n' >"$T/syntax.ini"

expect_bad unknown-key "t.*unknown-key.ini:3: .*width.*unknown key" "$T/unknown-key.ini" --out "$T/out-unknown-key"
expect_bad unknown-section "unknown-section.ini:2: \[boxes\]: unknown section" "$T/unknown-section.ini" --out "$T/out-unknown-section"
expect_bad non-number "nan.ini:2: \[large\] radius = four: not a number (allowed (0" "$T/nan.ini" --out "$T/out-non-number"
expect_bad negative-radius "negative.ini:2: .*radius.*out of range" "$T/negative.ini" --out "$T/out-negative-radius"
expect_bad wrong-unit "unit.ini:2: .*wrong dimension" "$T/unit.ini" --out "$T/out-wrong-unit"
expect_bad preset-conflict "conflict.ini:3: .*conflicts with cycles" "$T/conflict.ini" --out "$T/out-preset-conflict"
expect_bad bad-choice "enum.ini:2: .*coulomb | history" "$T/enum.ini" --out "$T/out-bad-choice"
expect_bad syntax "syntax.ini:2: syntax error" "$T/syntax.ini" --out "$T/out-syntax"
expect_bad gap-too-small "box.gap = 0.007 m is smaller than a large diameter" $P --set box.gap=7mm --steps 10 --out "$T/out-gap-too-small"
expect_bad unpackable "placed .* of .* spheres" $P --set small.volume_fraction=0.6 --set large.volume_fraction=0.3 --steps 10 --out "$T/out-unpackable"
expect_bad missing-preset "cannot read $T/nope.ini: No such file" "$T/nope.ini" --out "$T/out-missing-preset"
expect_bad bad-set "--set radius=3: expected section.key=value" $P --set radius=3 --out "$T/out-bad-set"
expect_bad set-unknown-key "unknown key spin in \[large\]" $P --set large.spin=3 --out "$T/out-set-unknown-key"
expect_bad run-lengths "conflicting run lengths" $P --steps 10 --cycles 2 --out "$T/out-run-lengths"
expect_bad unknown-option "unknown option --fast" $P --fast --out "$T/out-unknown-option"
expect_bad bad-seed "--seed -3: not an unsigned integer" $P --seed -3 --out "$T/out-bad-seed"
expect_bad zero-steps "--steps 0: must be >= 1" $P --steps 0 --out "$T/out-zero-steps"
expect_bad zero-threads "--threads 0: must be >= 1" $P --threads 0 --out "$T/out-zero-threads"
expect_bad too-many-threads "run.threads = 99 is out of range" $P --threads 99 --out "$T/out-too-many-threads"
expect_bad two-presets "unexpected argument" $P $P --out "$T/out-two-presets"
touch "$T/a-file"
expect_bad unwritable-out "cannot be created: .*a-file is not a directory" $P --steps 10 --out "$T/a-file/sub"
[ -f "$T/a-file" ] && [ ! -s "$T/a-file" ] || bad "unwritable-out: the file in the way was changed"

# ---------------------------------------------------------- outputs parse
"$H" $P --steps $STEPS --out "$T/run1" --quiet >"$T/run1.log" 2>"$T/run1.err"
rc=$?
if [ "$rc" != 0 ]; then
  bad "short run exited $rc: $(head -c 500 "$T/run1.err")"
else
  ok
fi
for f in manifest.json thermo.tsv series.tsv gr.tsv final.xyz checkpoint.bin; do
  [ -s "$T/run1/$f" ] && ok || bad "short run: $f missing or empty"
done
ls "$T/run1" | grep -q '\.tmp\.' && bad "short run: a temporary file was left behind" || ok
[ -s "$T/run1.err" ] && bad "--quiet run wrote to stderr: $(head -c 200 "$T/run1.err")" || ok
# the LAMMPS-style log: header, Step line, rows, Loop time, hash, rate
grep -q '^vlayer-headless [0-9]' "$T/run1.log" && grep -q '^seed 1$' "$T/run1.log" &&
  grep -q '^dt [0-9.e-]* s' "$T/run1.log" && grep -q '^preset presets/default.ini' "$T/run1.log" &&
  grep -q '^Step Time_s ' "$T/run1.log" && grep -q '^Loop time of [0-9.e+-]* on 1 threads for 3000 steps with 976 atoms$' "$T/run1.log" &&
  grep -q '^final_hash [0-9a-f]\{16\}$' "$T/run1.log" && grep -q '^particle_steps_per_s [0-9]' "$T/run1.log" &&
  ok || bad "log lacks the header, Step line, Loop time, final_hash or particle_steps_per_s: $(head -c 600 "$T/run1.log")"
# the rebuild count, in the log and the manifest alike
nr=$(sed -n 's/^neighbour_rebuilds //p' "$T/run1.log")
[ -n "$nr" ] && [ "$nr" -gt 0 ] && grep -q "\"rebuilds_this_process\": $nr," "$T/run1/manifest.json" &&
  ok || bad "log and manifest disagree on neighbour_rebuilds (log: '$nr')"
# a skin crossed within a few steps draws the note suggesting a larger one; the preset's does not
"$H" $P --steps 2000 --set numerics.skin=0.01mm --out "$T/thin-skin" --quiet >"$T/thin.log" 2>"$T/thin.err" &&
  grep -q 'note: the neighbour list was rebuilt every [0-9.]* steps (numerics.skin = 1e-05 m)' "$T/thin.err" &&
  ok || bad "a 0.01 mm skin ran without the larger-skin note: $(head -c 300 "$T/thin.err")"

if python3 - "$T/run1" "$T/run1.log" <<'EOF'
import json, sys, math
d, log = sys.argv[1], sys.argv[2]
m = json.load(open(d + "/manifest.json"))
need = ["seed", "steps", "dt", "n_large", "n_small", "final_hash", "wall_s", "particle_steps_per_s",
        "threads", "T_s", "T_L", "Tz_s", "Tz_L", "P", "P_small", "P_over_T", "P_over_T_err",
        "fit_chi2_dof", "T_dep", "D_L", "v_term", "T_FD", "segregation", "energy_residual",
        "max_overlap", "version", "compiler", "flags", "scene"]
missing = [k for k in need if k not in m]
assert not missing, "manifest lacks %s" % missing
assert m["steps"] == 3000 and m["seed"] == 1 and m["n_large"] + m["n_small"] == 976, m
assert len(m["final_hash"]) == 16 and int(m["final_hash"], 16) >= 0
assert m["scene"]["box"]["lx"] == 0.096 and m["scene"]["contact"]["tangential"] == "coulomb"
# measured by default.ini: temperatures, pressure, G(r) fit, segregation; not measured: MSD
for k in ["T_s", "T_L", "P", "P_small", "segregation"]:
    assert isinstance(m[k], float) and math.isfinite(m[k]), (k, m[k])
assert m["D_L"] is None and m["T_FD"] is None and m["v_term"] is None, "unmeasured keys must be null"
assert m["T_s"] > 0 and m["T_L"] > 0 and m["P"] > 0
assert m["final_hash"] in open(log).read()
# the flags the core was built with (the ones that decide its bits)
assert "-ffp-contract=off" in m["flags"] and "-ffast-math" not in m["flags"].replace("-fno-fast-math", ""), m["flags"]

def table(path, columns):
    head, rows = None, []
    for line in open(path):
        if line.startswith("#"):
            head = line[1:].split()
            continue
        if line.strip():
            rows.append([float(x) for x in line.split()])
    assert head is not None and all(c in head for c in columns), (path, head)
    assert rows and all(len(r) == len(head) for r in rows), (path, len(head))
    return head, rows

h, rows = table(d + "/thermo.tsv", ["Step", "Time_s", "T_L_J", "T_s_J", "KE_J"])
assert rows[0][0] == 0 and rows[-1][0] == 3000, (rows[0][0], rows[-1][0])
h, rows = table(d + "/gr.tsv", ["r_m", "G_LL", "G_LL_err", "G_LL_fit"])
assert abs(rows[1][0] - rows[0][0] - 0.0002) < 1e-12
h, rows = table(d + "/series.tsv", ["t_s", "T_large_J", "seg_fraction"])
xyz = open(d + "/final.xyz").read().splitlines()
n = int(xyz[0])
assert n == 976 and len(xyz) == n + 2, (n, len(xyz))
assert 'Lattice="0.096 0 0 0 0.096 0 0 0 0.0092' in xyz[1] and \
    "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:kind:S:1:id:I:1" in xyz[1] and 'pbc="T T F"' in xyz[1], xyz[1]
ids = set()
kinds = {"L": set(), "s": set()}  # radii of each kind
for line in xyz[2:]:
    f = line.split()
    assert f[0] == "Fe" and f[8] in kinds and len(f) == 10, f
    kinds[f[8]].add(float(f[7]))
    x, y = float(f[1]), float(f[2])
    assert 0 <= x < 0.096 and 0 <= y < 0.096
    ids.add(int(f[9]))
assert ids == set(range(n))
# the kind column tells the two sizes apart: one radius each, L the larger
assert len(kinds["L"]) == 1 and len(kinds["s"]) == 1 and min(kinds["L"]) > max(kinds["s"]), kinds
EOF
then ok; else bad "outputs do not parse as documented (python check above)"; fi

# ----------------------------------------------- same seed, same results
"$H" $P --steps $STEPS --out "$T/run2" --quiet >"$T/run2.log" 2>&1 || bad "second run failed"
python3 - "$T/run1/manifest.json" "$T/run2/manifest.json" <<'EOF' && ok || bad "two runs of seed 1 differ in hash or results"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
volatile = {"wall_s", "loop_s", "particle_steps_per_s"}
diff = [k for k in a if k not in volatile and a[k] != b.get(k)]
assert not diff, diff
EOF
cmp -s "$T/run1/final.xyz" "$T/run2/final.xyz" && cmp -s "$T/run1/thermo.tsv" "$T/run2/thermo.tsv" &&
  cmp -s "$T/run1/gr.tsv" "$T/run2/gr.tsv" && ok || bad "two runs of seed 1 wrote different tables"
"$H" $P --steps $STEPS --seed 2 --out "$T/run-seed2" --quiet >"$T/seed2.log" 2>&1
h1=$(sed -n 's/^final_hash //p' "$T/run1.log")
h2=$(sed -n 's/^final_hash //p' "$T/seed2.log")
[ -n "$h1" ] && [ "$h1" != "$h2" ] && ok || bad "seed 2 gave the hash of seed 1 ($h1 $h2)"
"$H" $P --steps $STEPS --threads 2 --out "$T/run-t2" --quiet >"$T/t2.log" 2>&1
h3=$(sed -n 's/^final_hash //p' "$T/t2.log")
[ "$h1" = "$h3" ] && ok || bad "--threads 2 changed the hash ($h1 vs $h3)"

# ------------------------------------------- existing output, checkpoints
before=$(ls -l --time-style=+%s.%N "$T/run1" | md5sum)
expect_bad exists-no-force "run1/manifest.json exists: not overwritten without --force" $P --steps 10 --out "$T/run1"
[ "$(ls -l --time-style=+%s.%N "$T/run1" | md5sum)" = "$before" ] && ok || bad "a refused run changed $T/run1"
"$H" $P --steps 10 --out "$T/run2" --force --quiet >/dev/null 2>&1 && ok || bad "--force did not replace outputs"

head -c 1000 "$T/run1/checkpoint.bin" >"$T/truncated.bin"
expect_bad truncated-checkpoint "truncated" $P --steps $STEPS --resume "$T/truncated.bin" --out "$T/out-truncated-checkpoint"
expect_bad other-scene-checkpoint "another scene.*seed = 1 in the checkpoint.*seed = 5 here" $P --seed 5 --steps $STEPS --resume "$T/run1/checkpoint.bin" --out "$T/out-other-scene-checkpoint"
expect_bad other-preset-checkpoint "another scene" presets/fig5-extrapeak.ini --steps $STEPS --resume "$T/run1/checkpoint.bin" --out "$T/out-other-preset-checkpoint"
python3 - "$T/run1/checkpoint.bin" "$T/version.bin" "$T/damaged.bin" <<'EOF'
import sys
b = bytearray(open(sys.argv[1], "rb").read())
v = bytearray(b); v[16:32] = b"9.9.9".ljust(16, b"\0")
open(sys.argv[2], "wb").write(v)
d = bytearray(b); d[len(d) // 2] ^= 0x40
open(sys.argv[3], "wb").write(d)
EOF
expect_bad version-checkpoint "written by version 9.9.9, this is version" $P --steps $STEPS --resume "$T/version.bin" --out "$T/out-version-checkpoint"
expect_bad damaged-checkpoint "damaged: checksum" $P --steps $STEPS --resume "$T/damaged.bin" --out "$T/out-damaged-checkpoint"
expect_bad missing-checkpoint "cannot read" $P --steps $STEPS --resume "$T/none.bin" --out "$T/out-missing-checkpoint"
expect_bad short-resume "beyond the requested last step" $P --steps 100 --resume "$T/run1/checkpoint.bin" --out "$T/out-short-resume"

# ----------------------------------------- SIGINT, checkpoint, --resume
LONG=60000
# with a trajectory frame every 7000 steps: the resumed trajectory must be the
# uninterrupted one (frames after the checkpoint cut, none twice)
DUMP="--dump-every 7000"
"$H" $P --steps $LONG $DUMP --out "$T/full" --quiet >"$T/full.log" 2>&1 || bad "uninterrupted long run failed"
hf=$(sed -n 's/^final_hash //p' "$T/full.log")
"$H" $P --steps $LONG $DUMP --out "$T/cut" --quiet >"$T/cut.log" 2>"$T/cut.err" &
pid=$!
# wait until the run is stepping (its Step line is out), then interrupt it
i=0
while [ $i -lt 100 ] && ! grep -q '^Step' "$T/cut.log" 2>/dev/null; do sleep 0.05; i=$((i + 1)); done
sleep 0.3
kill -INT $pid
wait $pid
rc=$?
if [ "$rc" != 130 ]; then
  bad "SIGINT: exit $rc, expected 130 (did the run finish first? $(tail -c 200 "$T/cut.log"))"
else
  ok
  [ -s "$T/cut/checkpoint.bin" ] && [ ! -e "$T/cut/manifest.json" ] && ok ||
    bad "SIGINT: expected checkpoint.bin and no manifest in $T/cut"
  grep -q "interrupted by signal 2 at step" "$T/cut.err" && ok || bad "SIGINT: no message naming the step"
  "$H" $P --steps $LONG $DUMP --out "$T/cut" --resume "$T/cut/checkpoint.bin" --quiet >"$T/resume.log" 2>&1
  rc=$?
  hr=$(sed -n 's/^final_hash //p' "$T/resume.log")
  [ "$rc" = 0 ] && [ -n "$hf" ] && [ "$hr" = "$hf" ] && ok ||
    bad "resume after SIGINT: exit $rc, hash '$hr', uninterrupted '$hf'"
  cmp -s "$T/cut/thermo.tsv" "$T/full/thermo.tsv" && cmp -s "$T/cut/final.xyz" "$T/full/final.xyz" && ok ||
    bad "resumed thermo.tsv or final.xyz differ from the uninterrupted run's"
  [ "$(grep -c '^Lattice' "$T/full/trajectory.xyz")" = 9 ] && cmp -s "$T/cut/trajectory.xyz" "$T/full/trajectory.xyz" && ok ||
    bad "resumed trajectory.xyz differs from the uninterrupted run's (or has not 9 frames)"
fi
# a trajectory is an output: not replaced without --force
mkdir -p "$T/traj-only" && : >"$T/traj-only/trajectory.xyz"
"$H" $P --steps 10 --dump-every 5 --out "$T/traj-only" --quiet >"$T/traj-only.log" 2>&1
rc=$?
[ "$rc" = 2 ] && grep -q "trajectory.xyz exists" "$T/traj-only.log" && [ ! -s "$T/traj-only/trajectory.xyz" ] && ok ||
  bad "an existing trajectory.xyz was not refused without --force (exit $rc)"

# --------------------------------------------------------------- replay
"$H" $P --steps $STEPS --hash-every 500 --out "$T/rec" --quiet >"$T/rec.log" 2>&1 || bad "--hash-every run failed"
[ "$(grep -c '^step [0-9]* hash ' "$T/rec/record.txt")" = 7 ] && grep -q "^end 3000 hash $h1" "$T/rec/record.txt" && ok ||
  bad "record.txt: expected 7 hash lines (0..3000 by 500) and 'end 3000 hash $h1'"
"$H" --replay "$T/rec/record.txt" >"$T/replay.log" 2>&1
rc=$?
[ "$rc" = 0 ] && grep -q "replay matched 8 hashes up to step 3000" "$T/replay.log" && ok ||
  bad "replay of record.txt: exit $rc: $(tail -c 300 "$T/replay.log")"
sed 's/^step 1500 hash \(.\)/step 1500 hash f/; s/^step 1500 hash ff/step 1500 hash 0f/' "$T/rec/record.txt" >"$T/tampered.txt"
cmp -s "$T/tampered.txt" "$T/rec/record.txt" && bad "test set-up: the tampered recording is unchanged"
"$H" --replay "$T/tampered.txt" >"$T/tampered.log" 2>&1
rc=$?
[ "$rc" = 3 ] && grep -q "replay diverged at step 1500" "$T/tampered.log" && ok ||
  bad "tampered recording: exit $rc (expected 3 naming step 1500): $(tail -c 300 "$T/tampered.log")"
head -n 20 "$T/rec/record.txt" >"$T/cut-rec.txt"
expect_bad truncated-recording "scene text ends\|without an 'end" --replay "$T/cut-rec.txt"
expect_bad replay-other-preset "another scene" presets/fig5-extrapeak.ini --replay "$T/rec/record.txt"
expect_bad replay-with-out "writes no files" --replay "$T/rec/record.txt" --out "$T/out-replay-with-out"
expect_bad replay-with-dump "writes no files" --replay "$T/rec/record.txt" --dump-every 10
expect_bad dump-every-zero "--dump-every 0: must be >= 1" $P --steps 10 --dump-every 0 --out "$T/out-dump-every-zero"

# ----------------------------------------------------------------- help
"$H" --help >"$T/help" 2>&1 && ok || bad "--help did not exit 0"
for w in --set --seed --steps --cycles --duration --out --threads --resume --replay --hash-every --dump-every --force --quiet \
         box.lx box.gap drive.gamma large.radius small.volume_fraction contact.stiffness contact.tangential \
         run.integrator run.steps_per_contact numerics.skin measure.gr measure.drag_count; do
  grep -q -- "$w" "$T/help" || bad "--help does not list $w"
done
ok

echo "headless_test: $checks checks, $failed failed"
if [ "$failed" != 0 ]; then
  echo "failed checks:$failures"
  exit 1
fi
exit 0
