#!/bin/sh
# tests/install_test.sh -- `make install` gives binaries that run from any
# directory and find their presets by bare name:
#  1. PREFIX=$T/usr: both binaries, run from an empty directory, open the
#     installed presets by name (with and without .ini) through the prefix
#     compiled in; an unknown name says where it looked.
#  2. PREFIX=/opt/vlayer DESTDIR=$T/stage: the files land under the staging
#     directory, the binaries name /opt/vlayer/share/vlayer/presets (the
#     prefix, not the staging directory) and run on $VLAYER_DATA.
# Builds into its own $T/build (at -O0: only the set-up is tested here), so
# the suite's build keeps its prefix. Run by tests/run.sh with BUILD set.
set -u
cd "$(dirname "$0")/.." || exit 2
SRC=$(pwd)
T=$(mktemp -d "${TMPDIR:-/tmp}/vlayer-install-test.XXXXXX") || exit 2
trap 'rm -rf "$T"' EXIT INT TERM

. tests/checks.sh

# the TUI needs a terminal: script(1) gives it one, TERM a known type
tui() { TERM=xterm script -qec "$*" /dev/null </dev/null; }

inst() { # log PREFIX [DESTDIR]
  make -s -C "$SRC" --no-print-directory BUILD="$T/build" OPT=-O0 PREFIX="$2" DESTDIR="${3:-}" \
    install >"$T/$1.log" 2>&1 || { echo "install_test: make install failed:"; tail -n 20 "$T/$1.log"; exit 1; }
}

# ---------------------------------------------------- 1. a real prefix
P=$T/usr
inst install "$P"
for f in bin/vlayer bin/vlayer-headless lib/libvlayer.a include/vlayer.h \
         share/vlayer/presets/fig3b-gr.ini share/vlayer/presets/default.ini; do
  [ -e "$P/$f" ] && ok || bad "make install PREFIX=$P did not install $f"
done
mkdir -p "$T/elsewhere"
cd "$T/elsewhere" || exit 2
unset VLAYER_DATA
if "$P/bin/vlayer-headless" fig3b-gr --steps 3 --out run --quiet >run.log 2>&1 &&
   grep -q "^preset $P/share/vlayer/presets/fig3b-gr.ini" run.log && [ -s run/final.xyz ]; then
  ok
else
  bad "installed vlayer-headless fig3b-gr from another directory: $(tail -n 3 run.log)"
fi
"$P/bin/vlayer-headless" default.ini --steps 3 --out run2 --quiet >run2.log 2>&1 &&
  grep -q "^preset $P/share/vlayer/presets/default.ini" run2.log && ok ||
  bad "installed vlayer-headless default.ini: $(tail -n 3 run2.log)"
tui "$P/bin/vlayer" fig3b-gr --max-frames 2 >tui.out 2>&1
rc=$?
if [ "$rc" = 0 ] && grep -q 'vlayer: 2 frames' tui.out; then ok; else
  bad "installed vlayer fig3b-gr from another directory: exit $rc, $(tail -c 300 tui.out)"
fi
# no argument: the installed default preset
tui "$P/bin/vlayer" --max-frames 1 >tui0.out 2>&1 && grep -q 'vlayer: 1 frames' tui0.out && ok ||
  bad "installed vlayer without a preset: $(tail -c 300 tui0.out)"
"$P/bin/vlayer-headless" no-such-preset --steps 3 --out run3 >nope.log 2>&1
rc=$?
if [ "$rc" = 2 ] && grep -q "no preset 'no-such-preset': looked for .*$P/share/vlayer/presets/no-such-preset.ini" nope.log &&
   [ ! -e run3 ]; then ok; else bad "unknown preset name: exit $rc, $(cat nope.log)"; fi
# ./presets comes before the installed ones
mkdir -p presets
sed 's/^seed = .*/seed = 4242/' "$P/share/vlayer/presets/default.ini" >presets/default.ini
"$P/bin/vlayer-headless" default --steps 3 --out run4 --quiet >run4.log 2>&1 &&
  grep -q '^preset presets/default.ini' run4.log && grep -q '^seed 4242' run4.log && ok ||
  bad "./presets/default.ini not preferred to the installed one: $(head -n 3 run4.log)"
cd "$SRC" || exit 2

# --------------------------------------------- 2. a staged installation
S=$T/stage
inst stage /opt/vlayer "$S"
[ -x "$S/opt/vlayer/bin/vlayer-headless" ] && [ -e "$S/opt/vlayer/share/vlayer/presets/fig2-segregation.ini" ] &&
  [ ! -e /opt/vlayer/bin/vlayer-headless ] && ok || bad "DESTDIR=$S: files not staged under $S/opt/vlayer"
"$S/opt/vlayer/bin/vlayer-headless" --help | grep -q '/opt/vlayer/share/vlayer/presets' && ok ||
  bad "the staged binary does not name its prefix /opt/vlayer in --help"
cd "$T/elsewhere" || exit 2
VLAYER_DATA=$S/opt/vlayer/share/vlayer "$S/opt/vlayer/bin/vlayer-headless" fig3b-gr --steps 3 \
  --out run5 --quiet >run5.log 2>&1 && grep -q "^preset $S/opt/vlayer/share/vlayer/presets/fig3b-gr.ini" run5.log && ok ||
  bad "VLAYER_DATA: the staged presets are not found: $(tail -n 3 run5.log)"
cd "$SRC" || exit 2

echo "install_test: $checks checks, $failed failed"
[ "$failed" = 0 ]
