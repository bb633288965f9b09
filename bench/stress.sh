#!/bin/sh
# stress.sh -- `make stress`: the stability stress map.
#   BUILD=build sh bench/stress.sh [CASE ...]
# Writes docs/bench/stress.tsv and prints it as a table. Exit status 1 when a
# case is BROKEN (a NaN or an escaped particle the health check let through).
set -eu
BUILD=${BUILD:-build}
BIN="$BUILD/bench/bench_stress"
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)
OUT="$ROOT/docs/bench"
[ -x "$BIN" ] || { echo "stress.sh: $BIN not built" >&2; exit 1; }
mkdir -p "$OUT"
RC=$(mktemp)
trap 'rm -f "$RC"' EXIT
{ "$BIN" "$@"; echo $? >"$RC"; } | tee "$OUT/stress.tsv.tmp" | awk -F'\t' '
  /^#/ { printf "%-26s %5s %5s %5s %5s %5s %-8s %6s %7s %-8s %s\n", "case", "t_c/dt", "Gamma", "rho_s", "rho_L", "r_L/r_s", "tangent.", "N", "steps", "outcome", "code: message"; next }
  { printf "%-26s %5s %5s %5s %5s %5s %-8s %6s %7s %-8s %s%s\n", $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, ($11 == "ok" ? "" : $11 ": "), ($12 == "-" ? "" : $12); fflush() }'
rc=$(cat "$RC")
mv "$OUT/stress.tsv.tmp" "$OUT/stress.tsv"
awk -F'\t' '!/^#/ { n[$10]++ } END { printf "# %d healthy, %d stopped by the health check, %d refused at init, %d BROKEN\n", n["healthy"], n["stopped"], n["refused"], n["BROKEN"] }' "$OUT/stress.tsv"
echo "# table: docs/bench/stress.tsv"
exit $rc
