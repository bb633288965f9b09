#!/bin/sh
# accuracy.sh -- `make bench-accuracy`: run time against error.
#   BUILD=build sh bench/accuracy.sh [a|b|c|d ...]   (default: all parts)
#   QUICK=1 ...   part (c) on a quarter-area box (same densities) for 1 + 2 periods
# Writes docs/bench/accuracy.tsv and the log-log plots docs/bench/accuracy-*.png,
# and prints a summary table.
set -eu
BUILD=${BUILD:-build}
BIN="$BUILD/bench/bench_accuracy"
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)
OUT="$ROOT/docs/bench"
[ -x "$BIN" ] || { echo "accuracy.sh: $BIN not built" >&2; exit 1; }
mkdir -p "$OUT"
ARGS="$*"
[ "${QUICK:-0}" = 1 ] && ARGS="$ARGS --quick"
# shellcheck disable=SC2086
"$BIN" $ARGS >"$OUT/accuracy.tsv.tmp"
mv "$OUT/accuracy.tsv.tmp" "$OUT/accuracy.tsv"
echo "# run time against error (rel_error = |value - reference| / |reference|; (b): |dE|/E0)"
awk -F'\t' '
  /^# d ref_check/ { print; next }
  /^#/ { next }
  { key = $1 "\t" $4; if (!(key in seen)) { seen[key] = 1; order[++n] = key }
    err[key, $2, $3] = $7; cpu[key, $2, $3] = $8; se[key, $3] = $9; val[key, $2, $3] = $5 }
  END {
    split("10 20 30 50 100 200", spc, " ")
    printf "%-2s %-24s %-19s", "", "quantity", "integrator"
    for (k = 1; k <= 6; k++) printf " %10s", "1/" spc[k]
    printf "\n"
    for (i = 1; i <= n; i++) {
      split(order[i], kq, "\t")
      split("verlet verlet-predict verlet-edge verlet-predict-edge", names, " ")
      for (g = 1; g <= 4; g++) {
        ig = names[g]
        if (!((order[i], ig, spc[1]) in err)) continue
        printf "%-2s %-24s %-19s", kq[1], kq[2], ig
        for (k = 1; k <= 6; k++) printf " %10.3g", err[order[i], ig, spc[k]]
        printf "\n"
      }
      if (kq[1] == "c") {
        printf "%-2s %-24s %-19s", "", "  (stat. error / ref)", ""
        for (k = 1; k <= 6; k++) { r = val[order[i], "verlet", spc[k]]; printf " %10.3g", (r != 0 ? se[order[i], spc[k]] / r : 0) }
        printf "\n"
      }
    }
    printf "%-2s %-24s %-19s", "", "cpu_s (c, verlet)", ""
    for (k = 1; k <= 6; k++) printf " %10.3g", cpu["c\tT_s", "verlet", spc[k]]
    printf "\n"
  }' "$OUT/accuracy.tsv"
awk -F'\t' '$1 == "c" && $3 == 500 { printf "# (c) reference dt = t_c/500: %s = %.5g +- %.2g, cpu %.1f s\n", $4, $5, $9, $8 }' "$OUT/accuracy.tsv"
if command -v gnuplot >/dev/null 2>&1; then
  (cd "$OUT" && gnuplot "$HERE/accuracy.gp") && echo "# plots: docs/bench/accuracy-*.png"
else
  echo "# gnuplot not found: no plots"
fi
echo "# table: docs/bench/accuracy.tsv"
