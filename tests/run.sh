#!/bin/sh
# tests/run.sh -- runs the whole suite; `make test` calls it as
#   BUILD=<build dir> sh tests/run.sh
# It runs every cmocka binary $BUILD/tests/test_*, the -O0 and -O2 builds of the
# determinism test ($BUILD/O0/tests/test_determinism) when it exists, and
# every executable tests/*_test.sh (with BUILD in the environment; exit 0
# passes, 77 skips, anything else fails). Each cmocka test counts once, each
# shell test once. The last line is exactly "N passed, N failed"; the exit
# status is nonzero when anything failed. VL_SANITIZE=1 (make sanitize) sets
# the sanitizers' options.
# T="NAME..." (make test T=test_observe, make check) runs only the named
# tests: a cmocka binary (test_determinism also takes its -O0 and -O2 builds)
# or a shell test (tui_test or tui_test.sh). A name that matches nothing is a
# failure, so a typo cannot pass.
set -u
cd "$(dirname "$0")/.." || exit 2
BUILD=${BUILD:-build}
export BUILD

if [ "${VL_SANITIZE:-0}" = 1 ]; then
  ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=0:detect_leaks=1:halt_on_error=1}
  UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  export ASAN_OPTIONS UBSAN_OPTIONS
fi

T=${T:-}
# wanted NAME: true when T is empty or names NAME (NAME.sh for a shell test)
wanted() {
  [ -z "$T" ] && return 0
  for t in $T; do
    [ "$t" = "$1" ] || [ "$t.sh" = "$1" ] && return 0
  done
  return 1
}
ran="" # the names of T that matched something

passed=0
failed=0
skipped=0
failures=""
out=$(mktemp "${TMPDIR:-/tmp}/vlayer-test.XXXXXX") || exit 2
trap 'rm -f "$out"' EXIT INT TERM

now() { date +%s.%N 2>/dev/null || date +%s; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }

# One cmocka binary: its output, then its counts from cmocka's summary lines
# ("[  PASSED  ] N test(s)." and "[  FAILED  ] N test(s), listed below:").
run_cmocka() {
  bin=$1
  name=$2
  echo "== $name"
  t0=$(now)
  "$bin" >"$out" 2>&1
  rc=$?
  t1=$(now)
  sed 's/^/   /' "$out"
  p=$(sed -n 's/^\[  PASSED  \] \([0-9][0-9]*\) test(s)\.$/\1/p' "$out" | tail -n 1)
  f=$(sed -n 's/^\[  FAILED  \] \([0-9][0-9]*\) test(s), listed below:$/\1/p' "$out" | tail -n 1)
  p=${p:-0}
  f=${f:-0}
  if [ "$rc" != 0 ] && [ "$f" = 0 ]; then
    f=1 # crashed or aborted before cmocka could report (e.g. a sanitizer)
    echo "   $name exited with status $rc without a cmocka failure report"
  fi
  if [ "$p" = 0 ] && [ "$f" = 0 ]; then
    f=1
    echo "   $name ran no test"
  fi
  passed=$((passed + p))
  failed=$((failed + f))
  [ "$f" != 0 ] && failures="$failures $name"
  echo "   ($name: $p passed, $f failed, $(elapsed "$t0" "$t1") s)"
}

found=0
for bin in "$BUILD"/tests/test_*; do
  [ -f "$bin" ] && [ -x "$bin" ] || continue
  case "$bin" in *.d|*.o) continue ;; esac
  found=1
  name=$(basename "$bin")
  wanted "$name" || continue
  ran="$ran $name"
  run_cmocka "$bin" "$name"
done
for opt in O0 O2; do
  if [ -x "$BUILD/$opt/tests/test_determinism" ] && wanted test_determinism; then
    run_cmocka "$BUILD/$opt/tests/test_determinism" "test_determinism (-$opt)"
  fi
done
if [ "$found" = 0 ]; then
  echo "no test binaries in $BUILD/tests: build them first (make test)"
  failed=$((failed + 1))
fi

for sh_test in tests/*_test.sh; do
  [ -f "$sh_test" ] && [ -x "$sh_test" ] || continue
  name=$(basename "$sh_test")
  wanted "$name" || continue
  ran="$ran $name"
  echo "== $name"
  t0=$(now)
  "./$sh_test" >"$out" 2>&1
  rc=$?
  t1=$(now)
  sed 's/^/   /' "$out"
  case "$rc" in
    0) passed=$((passed + 1)); verdict=passed ;;
    77) skipped=$((skipped + 1)); verdict=skipped ;;
    *) failed=$((failed + 1)); failures="$failures $name"; verdict="FAILED (status $rc)" ;;
  esac
  echo "   ($name: $verdict, $(elapsed "$t0" "$t1") s)"
done

for t in $T; do
  case " $ran " in
    *" $t "* | *" $t.sh "*) ;;
    *) echo "no test named $t (in $BUILD/tests or tests/*_test.sh)"
       failed=$((failed + 1)); failures="$failures $t" ;;
  esac
done

[ "$skipped" != 0 ] && echo "skipped: $skipped shell test(s)"
[ -n "$failures" ] && echo "failing:$failures"
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
