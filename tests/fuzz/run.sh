#!/bin/sh
# tests/fuzz/run.sh -- builds the libFuzzer targets with clang (ASan + UBSan)
# and runs each for FUZZ_RUNS executions over a copy of its seed corpus.
#   BUILD=build FUZZ_RUNS=1000000 sh tests/fuzz/run.sh     (make fuzz)
# Exit 0 when every target ran its executions without a crash, hang
# (-timeout) or sanitizer report; crash inputs land in $BUILD/fuzz/.
set -eu
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
FUZZ_RUNS=${FUZZ_RUNS:-1000000}
FUZZ_TIMEOUT_S=${FUZZ_TIMEOUT_S:-10}   # one input slower than this is a hang
CLANG=${CLANG:-clang}
D="$BUILD/fuzz"
mkdir -p "$D"
FLAGS="-std=gnu11 -g -O1 -ffp-contract=off -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -Icore -Iheadless $(pkg-config --cflags gsl inih)"
LIBS="$(pkg-config --libs gsl inih) -lm"
SRC="core/*.c core/*.h headless/checkpoint.c headless/headless.h tests/fuzz/*.c"
# rebuilt only when a source is newer than the targets
# shellcheck disable=SC2086
if [ ! -x "$D/fuzz_checkpoint" ] || [ -n "$(find $SRC -newer "$D/fuzz_checkpoint" 2>/dev/null)" ]; then
  mkdir -p "$D/obj"
  for c in core/*.c headless/checkpoint.c; do
    # the runtime's -fsanitize=fuzzer only at link; fuzzer-no-link instruments the code
    $CLANG $(echo "$FLAGS" | sed 's/-fsanitize=fuzzer,/-fsanitize=fuzzer-no-link,/') -c "$c" \
      -o "$D/obj/$(basename "$c" .c).o"
  done
  CORE_OBJ=$(for c in core/*.c; do printf '%s ' "$D/obj/$(basename "$c" .c).o"; done)
  $CLANG $FLAGS tests/fuzz/fuzz_preset.c $CORE_OBJ -o "$D/fuzz_preset" $LIBS
  $CLANG $FLAGS tests/fuzz/fuzz_checkpoint.c "$D/obj/checkpoint.o" $CORE_OBJ -o "$D/fuzz_checkpoint" $LIBS
fi
status=0
for t in preset checkpoint; do
  work="$D/corpus-$t"   # new inputs go here; the committed seeds stay as they are
  mkdir -p "$work"
  echo "fuzz_$t: $FUZZ_RUNS executions"
  if ! "$D/fuzz_$t" -runs="$FUZZ_RUNS" -timeout="$FUZZ_TIMEOUT_S" -max_len=65536 \
      -artifact_prefix="$D/crash-$t-" -print_final_stats=1 "$work" "tests/fuzz/corpus/$t" \
      >"$D/fuzz_$t.log" 2>&1; then
    status=1
    echo "fuzz_$t FAILED: see $D/fuzz_$t.log"
    tail -n 30 "$D/fuzz_$t.log"
  fi
  grep -E '^stat::number_of_executed_units|^stat::peak_rss_mb|^Done [0-9]+ runs' "$D/fuzz_$t.log" || true
done
exit $status
