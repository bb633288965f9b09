#!/bin/sh
# tests/replay/check.sh -- make replay-check: records each scene of
# tests/replay/scenes.h with $BUILD/vlayer-record (the whole core, gcc -O3
# with OpenMP), then replays every recording with vlayer-replay built by each
# compiler, level, libc and CPU below, and with $BUILD/vlayer-headless
# --replay on one and two threads (which reads the recording's INI text
# through libinih). Prints the matrix; exits
# 1 when a build is missing or any hash differs.
#   BUILD=<build dir> MAKE=make sh tests/replay/check.sh [SCENE...]
set -u
cd "$(dirname "$0")/../.." || exit 2
BUILD=${BUILD:-build}
MAKE=${MAKE:-make}
SCENES=${*:-layer dense}
out=$BUILD/replay-check
mkdir -p "$out"

# name | compiler | level | link flags | runner (empty: native)
BUILDS="gcc-O0|gcc|-O0||
gcc-O2|gcc|-O2||
gcc-O3|gcc|-O3||
clang-O2|clang|-O2||
musl-O2|musl-gcc|-O2|-static|
aarch64-O2|aarch64-linux-gnu-gcc|-O2|-static|qemu-aarch64"

arch_of() { case "$1" in aarch64*) echo aarch64 ;; *) uname -m ;; esac; }
libc_of() { case "$1" in musl*) echo musl ;; *) echo glibc ;; esac; }

status=0
echo "== recording with $BUILD/vlayer-record (gcc $(gcc -dumpfullversion) -O3, glibc, $(uname -m))"
for s in $SCENES; do
  "$BUILD/vlayer-record" "$s" >"$out/$s.rec" || { echo "   recording $s failed"; exit 1; }
  echo "   $s: $(grep -c ' hash ' "$out/$s.rec") hashes, $(grep -c param "$out/$s.rec") live changes -> $out/$s.rec"
done

echo "== replaying"
printf '   %-40s %-6s %s\n' "build" "scene" "result"
echo "$BUILDS" | while IFS='|' read -r name cc opt ld runner; do
  label="$cc $opt $(libc_of "$name") $(arch_of "$name")"
  if ! command -v "$cc" >/dev/null 2>&1; then
    printf '   %-40s %-6s %s\n' "$label" "-" "NOT BUILT: $cc not installed (sh .ci/install-deps clang musl aarch64)"
    echo fail >>"$out/failed"
    continue
  fi
  dir=$BUILD/replay-$name
  if ! $MAKE --no-print-directory -s BUILD="$dir" CC="$cc" OPT="$opt" LDFLAGS="$ld" \
       REPLAY_LABEL="$label" "$dir/vlayer-replay" >"$dir.log" 2>&1; then
    printf '   %-40s %-6s %s\n' "$label" "-" "BUILD FAILED (see $dir.log)"
    echo fail >>"$out/failed"
    continue
  fi
  for s in $SCENES; do
    if [ -n "$runner" ]; then
      line=$($runner "$dir/vlayer-replay" "$s" "$out/$s.rec" 2>&1)
    else
      line=$("$dir/vlayer-replay" "$s" "$out/$s.rec" 2>&1)
    fi
    rc=$?
    echo "   $line"
    [ "$rc" = 0 ] || echo fail >>"$out/failed"
  done
done
for threads in 1 2; do
  for s in $SCENES; do
    final=$("$BUILD/vlayer-headless" --replay "$out/$s.rec" --threads "$threads" 2>&1)
    rc=$?
    n=$(echo "$final" | sed -n 's/^replay matched \([0-9]*\) hashes.*/\1/p')
    h=$(echo "$final" | sed -n 's/^final_hash //p')
    printf '   %-40s %-6s %s\n' "vlayer-headless --replay, $threads thread(s)" "$s" \
      "$([ "$rc" = 0 ] && echo "${n} hashes equal, final $h" || echo "FAILED: $final")"
    [ "$rc" = 0 ] || echo fail >>"$out/failed"
  done
done
if [ -e "$out/failed" ]; then
  rm -f "$out/failed"
  echo "replay-check: FAILED (a build is missing or a hash differs)"
  exit 1
fi
echo "replay-check: every build replays every recording with equal hashes"
