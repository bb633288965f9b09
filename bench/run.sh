#!/bin/sh
# run.sh -- `make bench`: throughput table, side by side with LAMMPS when installed.
#
#   BUILD=build sh bench/run.sh                (make bench sets BUILD)
#   QUICK=1 ...                                 (shorter protocol everywhere, for a smoke run;
#                                                SREPS_QUICK=3 keeps 3 rounds of the median-of-3 rows)
#   LAMMPS_REPS=3 ...                           (LAMMPS repetitions; 0 skips LAMMPS)
#
# Rows (one process per row, so peak RSS is the row's own):
#   parity        lammps-parity, LAMMPS protocol: 1 period (79,760 steps) untimed, 2 timed, median of 5
#   fig2          fig2 scene (default contact model), 1 period untimed, 2 timed, median of 5
#   skipping      parity-full (history + every observable, 10 samples per period) against
#                 parity-noobs (history, no observables); the coulomb and the frictionless kernel
#                 (no observables) against parity-noobs: 1 period untimed, 1 timed; the four in
#                 turn, 3 rounds; each row the median round, each ratio the median of the rounds'
#                 own ratios (the host's load moves over minutes, and a ratio of runs minutes
#                 apart measured the load)
#   scaling       parity at 1x, 10x, 100x particles (box side x sqrt(10), same densities) in one
#                 process (bench_speed scaling): 10,000 steps untimed each, then 64 rounds of
#                 one slice per size (50 steps of 100x, 500 of 10x, 5,000 of 1x: the same
#                 particle-steps, about 0.4 s), the order reversed every other round; each row
#                 the median slice, the ratio the median of the rounds' own 100x/1x (the
#                 host's speed moves by up to 2x within seconds: runs a minute apart measured
#                 the host)
#   sampled       parity with every observable and a sample every 200 steps, at 1x, 10x and
#                 100x as the scaling rows (bench_speed scaling-sampled): 2,000 steps untimed,
#                 then 16 rounds of one slice per size (200 steps of 100x: one sample): what
#                 the samples (G(r) of every pair type, the clusters, ...) cost as N grows
#   lammps        bench/lammps/run.sh (the deck in.parity) one run at a time, 3 rounds, each
#                 after a parity run of the same protocol: the ratio is also given as the median of the rounds' own ratios
#   threads       parity at threads = 1 and 2: hashes must be equal
#   streams       bench_streams: 24 doubles per sphere as 24 arrays or 8 triples, at 1x and 100x
# The table goes to stdout and to docs/bench/speed.tsv.
set -eu
BUILD=${BUILD:-build}
BIN="$BUILD/bench/bench_speed"
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)
OUTDIR="$ROOT/docs/bench"
LAMMPS_REPS=${LAMMPS_REPS:-3}
QUICK=${QUICK:-0}
[ -x "$BIN" ] || { echo "run.sh: $BIN not built (make BUILD=$BUILD bench)" >&2; exit 1; }
mkdir -p "$OUTDIR"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT INT TERM

P=79760        # lammps-parity steps per vibration period
F=33333        # fig2 steps per period (dt = 1 us)
REPS=5; SREPS=3; SW=10000; ST=10000; SLICES=64; SLICE=50; OSLICES=16
if [ "$QUICK" = 1 ]; then
  P=8000; F=4000; REPS=3; SREPS=${SREPS_QUICK:-1}; SW=2000; ST=2000; SLICES=16; SLICE=25; OSLICES=4
  echo "# QUICK=1: shortened protocol (not the LAMMPS protocol)"
fi

row() { # label args...
  label=$1; shift
  printf '  running %-22s %s\n' "$label" "$*" >&2
  "$BIN" "$@" | sed "s/^[^\t]*/$label/" >>"$TMP/rows"
}

echo "# vlayer $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?'), $(cc --version | head -1)"
echo "# machine: $(nproc --all) cores,$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2); load average $(cut -d' ' -f1-3 /proc/loadavg) (shared: rates by CPU time)"
for f in lammps-parity fig2-segregation; do
  if [ -f "$ROOT/presets/$f.ini" ]; then echo "# scene: presets/$f.ini"; else echo "# scene: $f built in C (preset absent)"; fi
done
: >"$TMP/rows"
row parity            parity              --reps $REPS --warm $P --timed $((2 * P))
row fig2              fig2                --reps $REPS --warm $F --timed $((2 * F))
# median_round LABEL FILE: of LABEL's rounds in FILE, the median by ns per
# particle-step, with the rounds' count and their wall min..max
median_round() {
  awk -F'\t' -v OFS='\t' -v want="$1" '
    $1 != want {next}
    $2 == "FAILED" {failed = $0; next}
    {n++; ns[n] = $6; line[n] = $0; w = $8 + 0; if (n == 1 || w < lo) lo = w; if (n == 1 || w > hi) hi = w}
    END {
      if (failed != "") {print failed; exit}
      for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (ns[j] < ns[i]) {t = ns[i]; ns[i] = ns[j]; ns[j] = t; t = line[i]; line[i] = line[j]; line[j] = t}
      split(line[int((n + 1) / 2)], f, "\t")
      f[5] = n; f[9] = sprintf("%.4g", lo); f[10] = sprintf("%.4g", hi)
      out = f[1]; for (k = 2; k <= 13; k++) out = out OFS f[k]; print out
    }' "$2"
}
# summary: ratios on stdin, one per line -> "median (rounds: r1 r2 ...)", sorted
summary() {
  sort -g | awk '{q[++m] = $1} END {
    if (m) printf "%.2f (rounds:", m % 2 ? q[(m + 1) / 2] : (q[m / 2] + q[m / 2 + 1]) / 2
    for (i = 1; i <= m; i++) printf " %.2f", q[i]; if (m) printf ")"}'
}
# paired A B FILE: A's ns per particle-step over B's in the same round, summarised
paired() {
  awk -F'\t' -v a="$1" -v b="$2" '$2 != "FAILED" {ns[$1, $14] = $6; if ($1 == b) r[++n] = $14}
    END {for (i = 1; i <= n; i++) if (ns[a, r[i]] > 0) printf "%.6g\n", ns[a, r[i]] / ns[b, r[i]]}' "$3" | summary
}
: >"$TMP/skip"
r=1
while [ "$r" -le "$SREPS" ]; do
  for c in parity-noobs parity-full parity-coulomb parity-frictionless; do
    printf '  running %-22s %s, round %s of %s\n' "$c" "$c" "$r" "$SREPS" >&2
    "$BIN" "$c" --reps 1 --warm $P --timed $P | sed "s/^[^\t]*/$c/;s/\$/\t$r/" >>"$TMP/skip"
  done
  r=$((r + 1))
done
for c in parity-full parity-coulomb parity-frictionless parity-noobs; do median_round "$c" "$TMP/skip" >>"$TMP/rows"; done
SKIP_FULL=$(paired parity-noobs parity-full "$TMP/skip")
SKIP_COU=$(paired parity-coulomb parity-noobs "$TMP/skip")
SKIP_FR=$(paired parity-frictionless parity-noobs "$TMP/skip")
# rounds_line LABEL FILE: bench_speed's LABEL line (the rounds' medians and
# 100x/1x) in words
rounds_line() {
  awk -F'\t' -v want="$1" '$1 == want {printf "100x %.2f, 10x %.2f (each round'"'"'s 100x/1x, sorted: %s)", $3, $2, $4}' "$2"
}
# Scaling: the three sizes in one process, in alternating slices (see
# bench_speed.c); its peak RSS covers the three worlds at once
printf '  running %-22s %s rounds of %s steps at 100x\n' scaling "$SLICES" "$SLICE" >&2
"$BIN" scaling --reps $SLICES --warm $SW --timed $((SLICES * SLICE)) >"$TMP/scale"
grep -v '^scale-paired' "$TMP/scale" >>"$TMP/rows"
PAIRED=$(rounds_line scale-paired "$TMP/scale")

# every observable, sampled every 200 steps: the samples' pair searches (G(r),
# clusters) at 1x and 100x N
# (as the scaling rows: the sizes in one process, alternating slices of 200
# steps at 100x, one sample each)
printf '  running %-22s %s rounds of 200 steps at 100x\n' scaling-sampled "$OSLICES" >&2
"$BIN" scaling-sampled --reps $OSLICES --warm 2000 --timed $((OSLICES * 200)) >"$TMP/sampled"
grep -v '^sampled-paired' "$TMP/sampled" >>"$TMP/rows"
OPAIRED=$(rounds_line sampled-paired "$TMP/sampled")

LAMMPS_RATE=""; LAMMPS_CPU_RATE=""
if [ "$LAMMPS_REPS" -gt 0 ] && command -v lmp >/dev/null 2>&1; then
  printf '  running %-22s REPS=%s (1 period untimed, 2 timed)\n' lammps "$LAMMPS_REPS" >&2
  [ "$QUICK" = 1 ] && echo "# QUICK=1: LAMMPS still runs its own full protocol"
  # one LAMMPS run per round, each after a vlayer run of the same protocol
  : >"$TMP/lammps"; : >"$TMP/pair_lmp"
  r=1
  while [ "$r" -le "$LAMMPS_REPS" ]; do
    "$BIN" parity --reps 1 --warm $P --timed $((2 * P)) >"$TMP/vl_round"
    OUT="$TMP/lmp$r" REPS=1 sh "$HERE/lammps/run.sh" >"$TMP/lammps_round" 2>&1 || true
    sed "s/^np1 run 1:/np1 round $r:/" "$TMP/lammps_round" >>"$TMP/lammps"
    lr=$(tail -1 "$TMP/lammps_round" | awk '/particle-steps\/s/ {print $1}')
    vw=$(awk -F'\t' '$2 != "FAILED" {print $8}' "$TMP/vl_round")
    [ -n "$lr" ] && [ -n "$vw" ] && printf '%s\t%s\t%s\n' "$r" "$vw" "$lr" >>"$TMP/pair_lmp"
    r=$((r + 1))
  done
  med() { sort -g | awk '{a[NR] = $1} END {if (NR) print (NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2)}'; }
  LAMMPS_RATE=$(cut -f3 "$TMP/pair_lmp" | med)
  # LAMMPS's CPU-time rate: its Loop time (wall) times its own "% CPU use"
  LAMMPS_CPU_RATE=$(for f in "$TMP"/lmp*/log.np1.*; do
      awk '/^Loop time of/ {t = $4; s = $9; n = $12} /% CPU use/ {c = $1 + 0}
           END {if (c > 0) printf "%.6g\n", n * s / (t * c / 100)}' "$f"; done | med)
  LAMMPS_PAIRED=$(awk -F'\t' '{printf "%.6g\n", $2 / $3}' "$TMP/pair_lmp" | summary)
  sed 's/^/# lammps: /' "$TMP/lammps" | awk '!seen[$0]++' | grep -v '^# lammps: # lammps\|^# lammps: N=\|LAMMPS, 1 core, median of 1' || true
  echo "# lammps: $LAMMPS_RATE particle-steps/s (LAMMPS, 1 core, median of $LAMMPS_REPS rounds)"
fi
"$BIN" threads --reps $SREPS --warm $SW --timed $ST >"$TMP/threads" || true
printf '  running %-22s\n' streams >&2
"$BUILD/bench/bench_streams" --reps $SREPS >"$TMP/streams" || true

{
  printf '# %-20s %7s %6s %7s %4s %9s %10s %10s %21s %7s %6s %s\n' case N warm timed reps \
    ns/p-step p-steps/s "wall p/s" "wall min..max" RSS_MB B/part hash
  printf '# %-20s %7s %6s %7s %4s %9s %10s\n' "" "" "" "" "" "(CPU)" "(CPU)"
  awk -F'\t' '$2 == "FAILED" {print "  " $0; next}
    {printf "  %-20s %7s %6s %7s %4s %9s %10s %10s %10s..%-10s %7s %6s %s\n", $1,$2,$3,$4,$5,$6,$7,$8,$9,$10,$11,$12,$13}' \
    "$TMP/rows"
  echo
  awk -F'\t' -v lr="$LAMMPS_RATE" -v lc="$LAMMPS_CPU_RATE" -v paired="$PAIRED" -v lp="${LAMMPS_PAIRED:-}" \
      -v sk_full="$SKIP_FULL" -v sk_cou="$SKIP_COU" -v sk_fr="$SKIP_FR" -v opaired="$OPAIRED" '
    $1 == "parity" { p = $7; pw = $8 } $1 == "parity-full" { full = $6 }
    $1 == "scale-1x" { s1 = $6; n1 = $2 } $1 == "scale-10x" { s10 = $6; n10 = $2 } $1 == "scale-100x" { s100 = $6; n100 = $2; rss100 = $11 }
    $1 == "sampled-1x" { o1 = $6; on1 = $2 } $1 == "sampled-10x" { on10 = $2 }
    $1 == "sampled-100x" { o100 = $6; on100 = $2; orss100 = $11 }
    END {
      if (lr != "") {
        printf "  LAMMPS 1 core, same run: %.4g particle-steps/s (wall, median), %.4g (CPU time)\n", lr, lc
        printf "  vlayer / LAMMPS on lammps-parity, 1 core: %.2f by CPU time, %.2f by wall time; paired by round (wall): %s\n", p / lc, pw / lr, lp
      } else print "  LAMMPS: not run (lmp not installed or LAMMPS_REPS=0)"
      if (full > 0) printf "  skipping (cost per particle-step, median of the ratios paired by round): no observables / full = %s; kernels against history (no observables): coulomb %s, frictionless %s\n", sk_full, sk_cou, sk_fr
      if (s1 > 0) printf "  scaling (ns per particle-step relative to 1x, bound 1.5 at 100x): median slices 10x %.2f, 100x %.2f; median of the rounds: %s\n", s10 / s1, s100 / s1, paired
      if (o1 > 0 && o100 > 0) printf "  every observable, a sample every 200 steps: 100x costs %.2f x the 1x per particle-step (median slices); median of the rounds: %s\n", o100 / o1, opaired
      if (n100 > 0) printf "  memory (bound 1024 bytes per particle, all included): peak RSS of the scaling process (1x, 10x and 100x at once) %.0f bytes per particle\n", rss100 * 1048576 / (n1 + n10 + n100)
      if (on100 > 0) printf "  memory with every observable (the sampled process, 1x, 10x and 100x at once): peak RSS %.0f bytes per particle\n", orss100 * 1048576 / (on1 + on10 + on100)
    }' "$TMP/rows"
  awk -F'\t' '$2 == "FAILED" {print "  threads: FAILED " $3; next}
    {printf "  threads: hash at 1 thread %s, at 2 threads %s: %s; wall rate 1 thread %s, 2 threads %s p-steps/s (%.2fx)\n", $8, $9, $10, $6, $7, $7 / $6}' \
    "$TMP/threads"
  if [ -n "$LAMMPS_RATE" ]; then
    awk -F'\t' -v lr="$LAMMPS_RATE" '$2 != "FAILED" {printf "  2 threads / LAMMPS 1 core (wall) = %.2f\n", $7 / lr}' "$TMP/threads"
  fi
  echo
  echo "  memory streams on this machine (no vlayer code: the floor of the step's passes):"
  sed 's/^/  /' "$TMP/streams"
} | tee "$TMP/table"
{
  echo "# make bench, $(date -u +%Y-%m-%dT%H:%MZ), $(nproc --all) cores,$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), load $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "# columns: case N warm_steps timed_steps reps ns_per_particle_step(cpu) particle_steps_per_s(cpu) particle_steps_per_s(wall) min(wall) max(wall) peak_rss_MB bytes_per_particle hash"
  cat "$TMP/rows"
  [ -n "$LAMMPS_RATE" ] && printf 'lammps\t3432\t79760\t159520\t%s\t\t%s\t%s\n' "$LAMMPS_REPS" "$LAMMPS_CPU_RATE" "$LAMMPS_RATE"
  sed 's/^/# /' "$TMP/threads"
  sed 's/^/# /' "$TMP/table"
} >"$OUTDIR/speed.tsv"
echo "# written: docs/bench/speed.tsv"
