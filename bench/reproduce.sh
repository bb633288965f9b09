#!/bin/sh
# bench/reproduce.sh -- `make reproduce`: the paper reproduced claim by claim.
#
# Runs every presets/sweeps/repro-*.ini sweep with GNU parallel (JOBS at a
# time, default 2, one thread each), aggregates each (OUT/summary.tsv), then
# bench/reproduce.py analyses the runs, draws the PNGs with gnuplot and writes
# docs/reproduction.md with its tables in docs/reproduction/. Resumable: run it
# again and finished tasks are skipped, interrupted ones continue from their
# checkpoints (docs/sweeps.md).
#
#   make reproduce                    the study: runs/repro/, docs/reproduction.md
#   REPRO_QUICK=1 make reproduce      2 seeds per point, runs of 0.1-3 s: every
#                                     step in a few minutes, into runs/repro-quick/
#                                     and build/reproduction-quick.md (+ its tables
#                                     in build/reproduction-quick/): never the
#                                     committed results
#   REPRO_PARTS="fig2 fig5"           only these parts (names: bench/reproduce.py --plan)
#   REPRO_ANALYSE_ONLY=1              no runs: analyse what is there
#
# The full study's cost, CPU seconds measured one task at a time at --threads 1
# for 0.2-2 simulated s of each sweep (2-core host, load average 1.2-1.6),
# scaled to the sweep files' seeds and lengths:
#   fig2            8 x 160 s, 4.3 CPU s per simulated s     ~5,500 s
#   ctrl-nosmall, ctrl-largeonly  8 x 80 s each, 0.13-0.15   ~  180 s
#   ctrl-frictionless  4 x 80 s, 4.0                         ~1,300 s
#   fig3b           8 x 30 s,  3.6                           ~  860 s
#   fig3c (+4a)     8 x 30 s,  2.3                           ~  550 s
#   fig3c-small-rs  8 x 10 s,  72 (10,900 spheres, t_c 50 us) ~5,800 s
#   fig4b           4 forces x 8 x 25 s, 2.3                 ~1,850 s
#   fig4c           6 densities x 8 x 15 s, 2.0-5.4          ~2,650 s
#   fig5            8 x 20 s,  7.2                           ~1,150 s
#   sens-*          4 seeds x 15 s: t_c 25/50/100 us 3.4/1.7/0.9, dt/t_c 50/20/10
#                   4.9/1.9/0.9, the other 13 points 1.5      ~1,700 s
#   total ~21,500 CPU s: about 3 hours of wall time at JOBS=2 on two free cores,
#   from the first seconds of each task. Measured, two tasks at a time on a
#   2-core host that other work shared, one thread each: the joblogs' run
#   times sum to 41,500 s (fig2 14,000 s, fig3c-small-rs 9,700 s, fig4c's 48
#   tasks 5,300 s, fig4b's 32 tasks 2,600 s, fig5 2,000 s, fig3b 2,000 s,
#   ctrl-frictionless 1,600 s); the first 80 s of four fig2 tasks ran outside
#   the joblogs, 1,700-3,400 s each like the four logged, so the study took
#   about 48,000 s summed, 6-7 hours of wall time at JOBS=2. The last 80 s of
#   a fig2 task took 440-520 s (5.5-6.5 CPU s per simulated s: the clusters
#   bring contacts), the last 7 s of a fig3c-small-rs task 780-890 s. Plan
#   for 7 hours, and more on a shared host.
# Cut to fit (the figure ensembles keep 8 seeds): the presets' 50-100 s runs
# to 15-80 s (fig2 160 s), t_c = 50 us, dt = t_c/50 to t_c = 100 us,
# dt = t_c/10 (the sensitivity rows test that), r_s - 60 % in the 96 mm box for
# 10 s, the frictionless control and the sensitivity rows to 4 seeds.
set -eu
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
H="$BUILD/vlayer-headless"
JOBS=${JOBS:-2}
QUICK=${REPRO_QUICK:-0}
if [ "$QUICK" = 1 ]; then
  R=runs/repro-quick
  DOC=$BUILD/reproduction-quick.md
  TABLES=$BUILD/reproduction-quick
  QFLAG=--quick
else
  R=runs/repro
  DOC=docs/reproduction.md
  TABLES=docs/reproduction
  QFLAG=
fi
PARTS=${REPRO_PARTS:-$(python3 bench/reproduce.py --plan | cut -f1)}
LOGS=$R/logs
mkdir -p "$LOGS" "$TABLES"
t0=$(date +%s)

# plan line of one part: name, sweep file, quick duration, quick warmup
plan() { python3 bench/reproduce.py --plan | awk -F'\t' -v p="$1" '$1 == p'; }

failed=""
for p in $PARTS; do
  line=$(plan "$p")
  [ -n "$line" ] || { echo "reproduce: no part named $p (bench/reproduce.py --plan)" >&2; exit 2; }
  sweep=$(echo "$line" | cut -f2)
  opts="--out $R/$p"
  if [ "$QUICK" = 1 ]; then
    opts="$opts --duration $(echo "$line" | cut -f3) --set run.warmup=$(echo "$line" | cut -f4)"
  fi
  [ "${REPRO_ANALYSE_ONLY:-0}" = 1 ] && continue
  # the tasks: all, or in quick mode those of the first two seeds of the list
  if [ "$QUICK" = 1 ]; then
    seeds=$("$H" --sweep "$sweep" $opts --list | cut -f3 | awk '!s[$1]++' | head -n 2 | tr '\n' ' ')
    tasks=$("$H" --sweep "$sweep" $opts --list | awk -F'\t' -v s=" $seeds" 'index(s, " " $3 " ") { print $1 }')
  else
    tasks=$("$H" --sweep "$sweep" $opts --list | cut -f1)
  fi
  n=$(echo "$tasks" | wc -l)
  echo "reproduce: $p: $n tasks of $sweep ($(date -u +%H:%M:%S) UTC)"
  # Every task is handed to the sweep tool, which skips a complete one at once and
  # continues an interrupted or lengthened one (a longer duration in the sweep file)
  # from its checkpoint; parallel's own --resume would skip a lengthened task,
  # whose command line has not changed. The logs are appended to.
  # shellcheck disable=SC2086
  echo "$tasks" | parallel --will-cite --joblog "+$LOGS/$p.joblog" -j "$JOBS" \
    "$H" --sweep "$sweep" $opts --task {} --threads 1 --checkpoint-every 300 --quiet \
    '>>' "$LOGS/$p-task-{}.log" '2>&1' || failed="$failed $p"
  # the summary (exit 4 while seeds are missing, as in quick mode: not an error here)
  "$H" --sweep "$sweep" $opts --aggregate >/dev/null 2>"$LOGS/$p-aggregate.log" || true
  [ -f "$R/$p/summary.tsv" ] && cp "$R/$p/summary.tsv" "$TABLES/$p-summary.tsv"
done
t1=$(date +%s)
wall=$((t1 - t0))
[ "${REPRO_ANALYSE_ONLY:-0}" = 1 ] && wall=0 # no runs made: the report says n/a
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
[ -n "$(git status --porcelain -- core headless front bench presets 2>/dev/null)" ] && commit="$commit (with local changes)"
python3 bench/reproduce.py $QFLAG --headless "$H" --runs "$R" --out "$TABLES" --doc "$DOC" \
  --wall-s "$wall" --jobs "$JOBS" --commit "$commit" --parts "$PARTS"
echo "reproduce: $DOC, tables and plots in $TABLES/ ($wall s of runs)"
if [ -n "$failed" ]; then
  echo "reproduce: tasks failed in:$failed (logs in $LOGS/; their rows say not run)" >&2
  exit 1
fi
