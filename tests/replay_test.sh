#!/bin/sh
# tests/replay_test.sh -- gcc against clang (make test's short form of make
# replay-check): vlayer-replay built by gcc -O2 and by clang -O2 runs the
# short scene of tests/replay/scenes.h (3,000 steps, two live changes of the
# drive) and must print the same events and hashes, line for line. Run by
# tests/run.sh with BUILD set.
set -u
cd "$(dirname "$0")/.." || exit 2
BUILD=${BUILD:-build}
MAKE=${MAKE:-make}
MIN_HASHES=7 # hash lines of the short scene (every 500 steps and the end)
for cc in gcc clang; do
  if ! command -v "$cc" >/dev/null 2>&1; then
    echo "replay_test: $cc not installed (sh .ci/install-deps cc-clang)"
    exit 1
  fi
  dir=$BUILD/replay-test-$cc
  if ! $MAKE --no-print-directory -s BUILD="$dir" CC="$cc" OPT=-O2 LDFLAGS= CFLAGS= \
       REPLAY_LABEL="$cc -O2" "$dir/vlayer-replay" >"$dir.log" 2>&1; then
    echo "replay_test: building vlayer-replay with $cc failed:"
    cat "$dir.log"
    exit 1
  fi
  "$dir/vlayer-replay" --run short >"$dir.events" || { echo "replay_test: $cc's run failed"; exit 1; }
done
n=$(grep -c ' hash ' "$BUILD/replay-test-gcc.events")
if ! cmp -s "$BUILD/replay-test-gcc.events" "$BUILD/replay-test-clang.events"; then
  echo "replay_test: gcc and clang differ:"
  diff "$BUILD/replay-test-gcc.events" "$BUILD/replay-test-clang.events" | head -20
  exit 1
fi
if [ "$n" -lt "$MIN_HASHES" ]; then
  echo "replay_test: only $n hashes (expected $MIN_HASHES)"
  exit 1
fi
echo "gcc -O2 and clang -O2: the same $n hashes, final $(sed -n 's/^end .* hash //p' "$BUILD/replay-test-gcc.events")"
