#!/bin/sh
# tests/sweep_test.sh -- sweep files: bad files (exit 2 naming file, line and
# key), the expansion (--list: index, overrides, seed, directory; the grid in
# file order), fig4c's tasks are exactly the fig4-rhos-* presets' scenes,
# --task runs a task, skips a complete one and continues an interrupted one
# to the uninterrupted hash, refuses a complete run of another scene,
# --aggregate's means and standard errors against
# awk's from the manifests, missing seeds reported (exit 4), --slurm's script.
# Run by tests/run.sh with BUILD set. One line per failed check, then
# "N checks, N failed".
set -u
cd "$(dirname "$0")/.." || exit 2
BUILD=${BUILD:-build}
H="$BUILD/vlayer-headless"
[ -x "$H" ] || { echo "sweep_test: $H not built"; exit 1; }
T=$(mktemp -d "${TMPDIR:-/tmp}/vlayer-sweep-test.XXXXXX") || exit 2
trap 'rm -rf "$T"' EXIT INT TERM

. tests/checks.sh

# ------------------------------------------------------------ bad files
# expect_bad NAME NEEDLE TEXT: --list of a file holding TEXT exits 2 and
# stderr names NEEDLE.
expect_bad() {
  printf '%b' "$3" >"$T/$1.ini"
  "$H" --sweep "$T/$1.ini" --list >"$T/stdout" 2>"$T/stderr"
  rc=$?
  if [ "$rc" != 2 ]; then
    bad "bad sweep '$1': exit $rc, expected 2 ($(head -c 200 "$T/stderr"))"
  elif ! grep -q -- "$2" "$T/stderr"; then
    bad "bad sweep '$1': message does not name '$2': $(head -c 300 "$T/stderr")"
  else
    ok
  fi
}
G='[sweep]\npreset = default\nseeds = 1-2\nsteps = 100\n'
expect_bad unknown-key "unknown-key.ini:6: \[vary\] small.volume_fractio=0.1: unknown key volume_fractio" \
  "$G[vary]\nsmall.volume_fractio = 0.1\n"
expect_bad bad-value "bad-value.ini:6: \[vary\] small.volume_fraction=0.9: out of range" \
  "$G[vary]\nsmall.volume_fraction = 0.05, 0.9\n"
expect_bad bad-set "bad-set.ini:6: \[set\] drive.gamma=x: not a number" "$G[set]\ndrive.gamma = x\n"
expect_bad unknown-section "unknown-section.ini:6: \[grid\]: unknown section" "$G[grid]\na.b = 1\n"
expect_bad sweep-key "sweep-key.ini:2: \[sweep\] seed: unknown key" '[sweep]\nseed = 1\n'
expect_bad seeds "seeds.ini:3: \[sweep\] seeds = 3-1" '[sweep]\npreset = default\nseeds = 3-1\n'
expect_bad seeds-twice "a seed is given twice" '[sweep]\npreset = default\nseeds = 1-3, 2\n'
expect_bad no-seeds "seeds is missing" '[sweep]\npreset = default\n'
expect_bad two-lengths "a second run length" '[sweep]\npreset = default\nseeds = 1\nsteps = 5\ncycles = 2\n'
expect_bad vary-and-set "already in \[vary\] at line 6" "$G[vary]\ndrive.gamma = 3, 4\n[set]\ndrive.gamma = 3\n"
expect_bad seed-key "run.seed: the seeds come from \[sweep\] seeds" "$G[set]\nrun.seed = 4\n"
expect_bad no-preset "preset = nosuch" '[sweep]\npreset = nosuch\nseeds = 1\n'
expect_bad same-dir "same-dir.ini:6: \[vary\] large.radius: the values 4 mm and 4mm share the directory name" "$G[vary]\nlarge.radius = 4 mm, 4mm\n"
expect_bad scene "task 2 (small.radius=6mm, seed 1): .*box.gap = 0.0092 m is smaller than a small diameter" "$G[vary]\nsmall.radius = 1 mm, 6 mm\n"

# ------------------------------------------------------------ expansion
cat >"$T/grid.ini" <<EOF
# a 3 x 2 grid x 2 seeds on the default scene, short runs
[sweep]
preset = presets/default.ini
seeds = 7, 3
steps = 1200
out = $T/grid

[vary]
drive.gamma = 3.0, 3.5, 4.0
contact.friction = 0.1, 0.3   ; the fastest key

[set]
run.warmup = 0
EOF
"$H" --sweep "$T/grid.ini" --list >"$T/list" 2>"$T/stderr" || bad "--list of grid.ini failed: $(cat "$T/stderr")"
n=$(wc -l <"$T/list")
[ "$n" = 12 ] && ok || bad "--list: $n tasks, expected 3 x 2 x 2 = 12"
want="5	drive.gamma=3.5 contact.friction=0.1	3	$T/grid/drive.gamma=3.5,contact.friction=0.1/seed-3"
line=$(sed -n 6p "$T/list")
[ "$line" = "$want" ] && ok || bad "--list line of task 5: '$line', expected '$want'"
idx=$(cut -f1 "$T/list" | tr '\n' ' ')
[ "$idx" = "0 1 2 3 4 5 6 7 8 9 10 11 " ] && ok || bad "--list indexes: $idx"

# fig4c: 4 densities x 8 seeds; task 8k+s-1 is presets/fig4-rhos-<rho_k>.ini at seed s
"$H" --sweep presets/sweeps/fig4c.ini --list >"$T/fig4c.list" 2>"$T/stderr" || bad "--list fig4c: $(cat "$T/stderr")"
n=$(wc -l <"$T/fig4c.list")
[ "$n" = 32 ] && ok || bad "fig4c: $n tasks, expected 4 x 8 = 32"
# the same scene gives the same state: one step of task 18 (rho_s 0.072, seed 3)
# and of the preset itself end on the same hash
"$H" --sweep presets/sweeps/fig4c.ini --task 18 --steps 1 --out "$T/f4" --quiet >"$T/f4.log" 2>&1
h1=$(sed -n 's/^final_hash //p' "$T/f4.log")
"$H" presets/fig4-rhos-0.072.ini --seed 3 --steps 1 --out "$T/f4p" --quiet >"$T/f4p.log" 2>&1
h2=$(sed -n 's/^final_hash //p' "$T/f4p.log")
if [ -n "$h1" ] && [ "$h1" = "$h2" ]; then ok
else bad "fig4c task 18 hash '$h1' != fig4-rhos-0.072 seed 3 hash '$h2'"; fi
"$H" presets/fig4-rhos-0.060.ini --seed 3 --steps 1 --out "$T/f4q" --quiet >"$T/f4q.log" 2>&1
h3=$(sed -n 's/^final_hash //p' "$T/f4q.log")
[ -n "$h3" ] && [ "$h3" != "$h1" ] && ok || bad "the 0.060 preset has the 0.072 task's hash: the check cannot tell scenes apart"

# ------------------------------------------------------------- tasks
for i in 0 1 2 3 4 5 6 7 8 9; do
  "$H" --sweep "$T/grid.ini" --task $i --quiet >"$T/task$i.log" 2>&1 || bad "--task $i failed: $(tail -n 3 "$T/task$i.log")"
done
# a complete task exits 0 at once and leaves its files as they are
m0="$T/grid/drive.gamma=3.0,contact.friction=0.1/seed-7/manifest.json"
cp "$m0" "$T/m0"
"$H" --sweep "$T/grid.ini" --task 0 --quiet >"$T/again.log" 2>&1
rc=$?
if [ "$rc" = 0 ] && grep -q "complete in" "$T/again.log" && cmp -s "$m0" "$T/m0" \
   && ! grep -q "^Loop time" "$T/again.log"; then ok
else bad "a complete task ran again or failed (exit $rc): $(head -c 300 "$T/again.log")"; fi
# an interrupted task (a shorter run left its checkpoint) continues to the
# hash of the task run in one go
"$H" --sweep "$T/grid.ini" --task 10 --steps 500 --quiet >"$T/t10a.log" 2>&1
"$H" --sweep "$T/grid.ini" --task 10 --quiet >"$T/t10b.log" 2>&1
h10=$(sed -n 's/^final_hash //p' "$T/t10b.log")
"$H" --sweep "$T/grid.ini" --task 10 --out "$T/grid-once" --quiet >"$T/t10c.log" 2>&1
h10once=$(sed -n 's/^final_hash //p' "$T/t10c.log")
if grep -q "continuing from its checkpoint" "$T/t10b.log" && grep -q "^resumed from" "$T/t10b.log" \
   && [ -n "$h10" ] && [ "$h10" = "$h10once" ]; then ok
else bad "interrupted task 10: resumed '$h10' vs in one go '$h10once' ($(grep -c continuing "$T/t10b.log") resume lines)"; fi
"$H" --sweep "$T/grid.ini" --task 12 >"$T/stdout" 2>"$T/stderr"
[ $? = 2 ] && grep -q "tasks 0..11" "$T/stderr" && ok || bad "--task 12 of 12 tasks: not refused naming 0..11"

# ----------------------------------------------------------- aggregate
# task 11 not run: point (4.0, 0.3) misses seed 3
"$H" --sweep "$T/grid.ini" --aggregate >"$T/agg.log" 2>"$T/agg.err"
rc=$?
[ "$rc" = 4 ] && ok || bad "--aggregate with a missing seed: exit $rc, expected 4"
grep -q "point drive.gamma=4.0,contact.friction=0.3: 1 of 2 seeds complete; missing seeds 3" "$T/agg.err" \
  && ok || bad "--aggregate does not report the missing seed: $(cat "$T/agg.err")"
"$H" --sweep "$T/grid.ini" --task 11 --quiet >/dev/null 2>&1
"$H" --sweep "$T/grid.ini" --aggregate >"$T/agg.log" 2>"$T/agg.err"
rc=$?
[ "$rc" = 0 ] && ok || bad "--aggregate of a complete sweep: exit $rc ($(cat "$T/agg.err"))"
S="$T/grid/summary.tsv"
rows=$(grep -vc '^#' "$S")
[ "$rows" = 6 ] && ok || bad "summary.tsv: $rows rows, expected 6 points"
# mean and standard error of max_overlap and of T_s for point (3.5, 0.3)
# from the two manifests, with awk (sample sd / sqrt(n))
cols=$(grep '^# drive.gamma' "$S" | sed 's/^# //')
for key in max_overlap T_s; do
  col=$(echo "$cols" | tr ' ' '\n' | grep -nx "$key" | cut -d: -f1)
  if [ -z "$col" ]; then bad "summary.tsv has no column $key: $cols"; continue; fi
  got=$(awk -v c="$col" '!/^#/ && $1 == "3.5" && $2 == "0.3" { print $c, $(c + 1), $NF }' "$S")
  want=$(for s in 7 3; do
           sed -n "s/^  \"$key\": \([^,]*\),\$/\1/p" "$T/grid/drive.gamma=3.5,contact.friction=0.3/seed-$s/manifest.json"
         done | awk '{ x[NR] = $1; m += $1 } END { m /= NR; for (i = 1; i <= NR; i++) v += (x[i] - m)^2;
                     printf "%.10g %.10g %d", m, sqrt(v / (NR - 1)) / sqrt(NR), NR }')
  if awk -v g="$got" -v w="$want" 'BEGIN { split(g, a); split(w, b);
        for (i = 1; i <= 2; i++) { d = a[i] - b[i]; if (d < 0) d = -d; s = b[i] < 0 ? -b[i] : b[i];
          if (!(d <= 1e-9 * s) || a[i] == "") exit 1 }
        exit !(a[3] == b[3] && b[2] > 0) }'; then ok
  else bad "summary $key of (3.5, 0.3): '$got', awk from the manifests '$want'"; fi
done
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); p=d['summary'][3];
assert d['complete'] and p['point']=='drive.gamma=3.5,contact.friction=0.3', p['point']
assert p['n_seeds']==2 and sorted(p['final_hash'])==['3','7'] and p['n']['max_overlap']==2
assert 'wall_s' not in p['mean'] and 'seed' not in p['mean']" "$T/grid/summary.json" 2>"$T/py.err" \
  && ok || bad "summary.json: $(tail -n 2 "$T/py.err")"

# a task whose manifest says it failed: reported, not averaged, not re-run
m11="$T/grid/drive.gamma=4.0,contact.friction=0.3/seed-3/manifest.json"
sed 's/"status": "ok"/"status": "VL_ERR_NUMERIC"/' "$m11" >"$T/m11" && cp "$T/m11" "$m11"
"$H" --sweep "$T/grid.ini" --aggregate >/dev/null 2>"$T/agg.err"
rc=$?
if [ "$rc" = 4 ] && grep -q "task 11 (drive.gamma=4.0,contact.friction=0.3, seed 3) failed: status VL_ERR_NUMERIC" "$T/agg.err" \
   && grep -q "1 of 2 seeds complete; failed seeds 3" "$T/agg.err"; then ok
else bad "--aggregate with a failed seed: exit $rc, $(cat "$T/agg.err")"; fi
python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['summary'][5]
assert p['failed']==[3] and p['seeds_done']==[7] and p['n_seeds']==1 and p['missing']==[], p" "$T/grid/summary.json" 2>"$T/py.err" \
  && ok || bad "summary.json of a failed seed: $(tail -n 1 "$T/py.err")"
"$H" --sweep "$T/grid.ini" --task 11 --quiet >/dev/null 2>"$T/stderr"
[ $? = 3 ] && grep -q "failed before" "$T/stderr" && ok || bad "--task of a failed task: not exit 3: $(cat "$T/stderr")"

# a complete run of another scene (its scene hash not the task's: the sweep
# file or preset edited since): not counted, not run over, and said so
m0="$("$H" --sweep "$T/grid.ini" --list | awk -F'\t' '$1 == 0 { print $4 }')/manifest.json"
grep -q '"scene_hash": "[0-9a-f]\{16\}"' "$m0" && ok || bad "manifest without a scene_hash: $m0"
sed 's/"scene_hash": "[0-9a-f]*"/"scene_hash": "0123456789abcdef"/' "$m0" >"$T/m0" && cp "$T/m0" "$m0"
"$H" --sweep "$T/grid.ini" --aggregate >/dev/null 2>"$T/agg.err"
rc=$?
if [ "$rc" = 4 ] && grep -q "task 0 (.*, seed 7) not counted: the run in .* is of another scene (scene hash 0123456789abcdef" "$T/agg.err"; then ok
else bad "--aggregate with a run of another scene: exit $rc, $(cat "$T/agg.err")"; fi
python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['summary'][0]
assert p['failed']==[7] and p['seeds_done']==[3] and p['n_seeds']==1, p" "$T/grid/summary.json" 2>"$T/py.err" \
  && ok || bad "summary.json of a run of another scene: $(tail -n 1 "$T/py.err")"
"$H" --sweep "$T/grid.ini" --task 0 --quiet >/dev/null 2>"$T/stderr"
[ $? = 3 ] && grep -q "task 0: the run in .* is of another scene" "$T/stderr" && ok \
  || bad "--task of a run of another scene: not exit 3: $(cat "$T/stderr")"

# --------------------------------------------------------------- slurm
"$H" --sweep "$T/grid.ini" --slurm --steps 900 --set contact.restitution=0.85 >"$T/job.sh" 2>"$T/stderr"
if grep -qx '#SBATCH --array=0-11' "$T/job.sh" && grep -q '^#SBATCH --requeue$' "$T/job.sh" \
   && grep -q '^#SBATCH --signal=TERM@' "$T/job.sh" && grep -q '^#SBATCH --time=' "$T/job.sh" \
   && grep -q '^#SBATCH --cpus-per-task=1$' "$T/job.sh" \
   && grep -q -- "--task \"\$SLURM_ARRAY_TASK_ID\" --checkpoint-every [0-9]* --quiet --set 'contact.restitution=0.85' --steps 900" "$T/job.sh" \
   && sh -n "$T/job.sh"; then ok
else bad "--slurm script: $(cat "$T/job.sh" "$T/stderr")"; fi

# ---------------------------------------------------------------- help
"$H" --help >"$T/help" 2>&1
for w in --sweep --list --task --slurm --aggregate --checkpoint-every "4 --aggregate"; do
  grep -q -- "$w" "$T/help" && ok || bad "--help does not list $w"
done
"$H" --list >/dev/null 2>"$T/stderr"
[ $? = 2 ] && grep -q "go with --sweep" "$T/stderr" && ok || bad "--list without --sweep not refused"
"$H" --sweep "$T/grid.ini" >/dev/null 2>"$T/stderr"
[ $? = 2 ] && grep -q "give one of --list" "$T/stderr" && ok || bad "--sweep without a command not refused"

echo "$checks checks, $failed failed"
[ "$failed" = 0 ]
