#!/usr/bin/env bash
# tui_test.sh -- drives `vlayer` inside a detached tmux pane of fixed size and
# reads the screen back with capture-pane: panels and their numbers, help,
# pause, resize, a live Gamma change, colour roles vs NO_COLOR, quit and
# SIGINT with the terminal restored, --max-frames, and (when the headless
# runner can replay) a recording made through key presses replayed with every
# hash matching. Exit status 0 when every check passed.
set -u
export LC_ALL=C.UTF-8    # braille and Greek letters in the captured screen
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD:-build}
case $BUILD in /*) ;; *) BUILD=$ROOT/$BUILD ;; esac
BIN=$BUILD/vlayer
HEADLESS=$BUILD/vlayer-headless
COLS=110 ROWS=34            # the pane [characters]
WAIT_S=20                   # longest wait for a screen condition [s]
# under ASan + UBSan the TUI steps ~30x slower: the preset's 1 s warmup before
# the first sample then takes ~30 s of wall time on a loaded host
[ "${VL_SANITIZE:-0}" = 1 ] && WAIT_S=90

command -v tmux >/dev/null || { echo "tui_test: tmux not installed"; exit 1; }
[ -x "$BIN" ] || { echo "tui_test: $BIN not built"; exit 1; }

TMP=$(mktemp -d)
SOCK="vltui$$"
T() { tmux -L "$SOCK" -f /dev/null "$@"; }
cleanup() { T kill-server 2>/dev/null; rm -rf "$TMP"; }
trap cleanup EXIT
# a session that outlives every test's: killing the test's own session then
# never leaves the server empty, which would make it exit while the next
# new-session connects ("server exited unexpectedly")
T new-session -d -s keep "sleep 100000"

fails=0 passes=0
ok()   { passes=$((passes + 1)); echo "ok   $1"; }
bad()  { fails=$((fails + 1)); echo "FAIL $1"; [ -n "${2:-}" ] && printf '%s\n' "$2" | sed 's/^/     /'; }
screen() { T capture-pane -p -t vl; }
# wait_for REGEX: polls the screen until it matches (grep -E)
wait_for() {
    local i
    for ((i = 0; i < WAIT_S * 10; i++)); do
        screen | grep -Eq -- "$1" && return 0
        sleep 0.1
    done
    return 1
}
wait_file() { local i; for ((i = 0; i < WAIT_S * 10; i++)); do [ -s "$1" ] && return 0; sleep 0.1; done; return 1; }
# sim time shown in the status line [s]
sim_time() { screen | head -1 | sed -n 's/.*t=\([0-9.]*\)s.*/\1/p'; }

# start NAME ARGS...: runs vlayer in a fresh pane; the wrapper records the exit
# status and the terminal modes after vlayer returned.
start() {
    local name=$1; shift
    cat >"$TMP/run-$name.sh" <<EOF
cd "$ROOT"
$BIN $* 2>"$TMP/$name.err"
echo \$? >"$TMP/$name.exit"
stty -a >"$TMP/$name.stty" 2>&1
sleep 600
EOF
    T kill-session -t vl 2>/dev/null
    T new-session -d -s vl -x $COLS -y $ROWS "env LANG=C.UTF-8 TERM=tmux-256color ${VLENV:-} bash $TMP/run-$name.sh"
}
restored() { grep -Eq '(^| )icanon( |$)' "$1" && grep -Eq '(^| )echo( |$)' "$1"; }

# ------------------------------------------------------------ main session
start main --max-frames 100000 --seed 3
if wait_for 'steps/s'; then ok "status line drawn"; else bad "status line drawn" "$(screen)"; fi

# let statistics accumulate
sleep 3
S=$(screen)
for panel in 'top view' 'G_LL\(r\)' 'temperatures' 'segregation' '\?help' 'qquit' 'seed 3'; do
    if grep -Eq -- "$panel" <<<"$S"; then ok "panel/label '$panel' shown"; else bad "panel/label '$panel' shown" "$S"; fi
done
status=$(head -1 <<<"$S")
if grep -Eq 'N_L [1-9][0-9]*  ?N_s [1-9][0-9]*' <<<"$status"; then ok "status: N_L and N_s > 0"; else bad "status: N_L and N_s > 0" "$status"; fi
if grep -Eq '[1-9][0-9.]*e\+0[3-9] steps/s' <<<"$status"; then ok "status: steps/s >= 1e3"; else bad "status: steps/s >= 1e3" "$status"; fi
if grep -Eq 'Γ 3\.50' <<<"$status" && grep -Eq 'ν 30\.0Hz' <<<"$status"; then ok "status: Gamma 3.50, nu 30 Hz"; else bad "status: Gamma 3.50, nu 30 Hz" "$status"; fi
if grep -Eq 'RTF 0?\.?[0-9]' <<<"$status"; then ok "status: real-time factor"; else bad "status: real-time factor" "$status"; fi
# spheres drawn: braille cells in the top view (the layer covers much of it)
nb=$(printf '%s' "$S" | LC_ALL=C grep -ao $'\xe2[\xa0-\xa3][\x80-\xbf]' | wc -l)
if [ "$nb" -gt 300 ]; then ok "top view: $nb braille cells"; else bad "top view: braille cells > 300 (got $nb)" "$S"; fi
# temperatures with error bars and units (needs samples: the preset measures them)
for q in 'T_s +\(?[0-9.]+( ± (≥)?[0-9.]+\))?e[-+][0-9]+ J' 'T_L +\(?[0-9.]+( ± (≥)?[0-9.]+\))?e[-+][0-9]+ J' \
         'P +\(?[0-9.]+( ± (≥)?[0-9.]+\))?e[-+][0-9]+ Pa' 'P/T +\(?[0-9.]+( ± (≥)?[0-9.]+\))?e[-+][0-9]+ m\^-3' \
         'T_dep \(?[0-9.]+( ± (≥)?[0-9.]+\))?e[-+][0-9]+ J'; do
    if wait_for "$q"; then ok "temperatures panel: /$q/"; else bad "temperatures panel: /$q/" "$(screen)"; fi
done
if wait_for 'largest cluster [01]\.[0-9]+'; then ok "segregation value shown"; else bad "segregation value shown" "$(screen)"; fi
if screen | grep -Eq '2r_L\+2r_s=10\.4'; then ok "G(r): marker at 2r_L+2r_s = 10.4 mm"; else bad "G(r): marker at 2r_L+2r_s = 10.4 mm" "$(screen)"; fi

# time advances while running
t1=$(sim_time); sleep 1; t2=$(sim_time)
if awk -v a="$t1" -v b="$t2" 'BEGIN { exit !(b > a) }'; then ok "sim time advances ($t1 -> $t2 s)"; else bad "sim time advances ($t1 -> $t2 s)"; fi

# help from the key table
T send-keys -t vl '?'
if wait_for 'vlayer help: keys' && screen | grep -q 'pause / resume' && screen | grep -q 'start / stop recording'; then
    ok "? shows the help"; else bad "? shows the help" "$(screen)"; fi
T send-keys -t vl 'x'
if wait_for '^' && ! { sleep 0.3; screen | grep -q 'vlayer help: keys'; }; then ok "a key closes the help"; else bad "a key closes the help" "$(screen)"; fi

# pause: the status says so and the simulated time stands still
T send-keys -t vl 'p'
if wait_for '\[paused\]'; then ok "p shows paused"; else bad "p shows paused" "$(screen)"; fi
t1=$(sim_time); sleep 1; t2=$(sim_time)
if [ -n "$t1" ] && [ "$t1" = "$t2" ]; then ok "paused: time stays at $t1 s"; else bad "paused: time stays ($t1 -> $t2)"; fi
T send-keys -t vl '.'
# the step's frame is drawn when it is done: poll (paused, the status shows
# t to the microsecond; a sanitized TUI's frame is a fraction of a millisecond)
for ((i = 0; i < WAIT_S * 10; i++)); do
    t3=$(sim_time)
    awk -v a="$t2" -v b="$t3" 'BEGIN { exit !(b > a) }' && break
    sleep 0.1
done
if awk -v a="$t2" -v b="$t3" 'BEGIN { exit !(b > a) }'; then ok "single step advances ($t2 -> $t3 s)"; else bad "single step advances ($t2 -> $t3 s)"; fi
T send-keys -t vl 'p'
if wait_for '^t='; then ok "p resumes"; else bad "p resumes" "$(screen | head -1)"; fi

# a live Gamma change goes through the core and shows in the status line
T send-keys -t vl 'G'; T send-keys -t vl 'G'
if wait_for 'Γ 3\.70'; then ok "G G raises Gamma to 3.70"; else bad "G G raises Gamma to 3.70" "$(screen | head -1)"; fi
T send-keys -t vl 'g'
if wait_for 'Γ 3\.60'; then ok "g lowers Gamma to 3.60"; else bad "g lowers Gamma to 3.60" "$(screen | head -1)"; fi

# side view shows the plates
T send-keys -t vl 'v'
if wait_for 'side view x-z  plate z_b [-+][0-9.]+ mm'; then ok "v shows the side view"; else bad "v shows the side view" "$(screen)"; fi
T send-keys -t vl 'v'

# resize: too small, then a redrawn screen of the new size
T resize-window -t vl -x 60 -y 18
if wait_for 'terminal too small: 60x18'; then ok "small pane: 'terminal too small'"; else bad "small pane: 'terminal too small'" "$(screen)"; fi
T resize-window -t vl -x 96 -y 30
if wait_for 'steps/s'; then
    S=$(screen)
    last=$(tail -1 <<<"$S")
    box=$(grep -m1 'top view' <<<"$S")
    # the top view is square in dots: 28 rows -> 2 x 26 + 2 columns
    if grep -q 'quit' <<<"$last" && [ "$(wc -l <<<"$S")" -eq 30 ] && ! grep -q 'too small' <<<"$S" &&
       box=${box%%┐*} && [ "${#box}" -eq 53 ]; then
        ok "resized pane redrawn at 96x30"
    else
        bad "resized pane redrawn at 96x30" "$S"
    fi
else
    bad "resized pane redrawn" "$(screen)"
fi

# colour roles are used (NO_COLOR run below has none)
if T capture-pane -p -e -t vl | grep -q $'\e\[[0-9;]*3[1-7]m\|\e\[[0-9;]*38;5;[0-9]*m'; then ok "colours in use"; else bad "colours in use"; fi

# q quits with status 0 and the terminal restored
T send-keys -t vl 'q'
if wait_file "$TMP/main.exit" && [ "$(cat "$TMP/main.exit")" = 0 ]; then ok "q exits with status 0"; else bad "q exits with status 0" "$(cat "$TMP/main.exit" "$TMP/main.err" 2>/dev/null)"; fi
sleep 0.3
if restored "$TMP/main.stty"; then ok "terminal restored after q (icanon echo)"; else bad "terminal restored after q" "$(cat "$TMP/main.stty")"; fi

# ------------------------------------------------------------ NO_COLOR
VLENV="NO_COLOR=1" start mono --max-frames 100000
if wait_for 'steps/s'; then
    sleep 0.5
    if T capture-pane -p -e -t vl | grep -q $'\e\[[0-9;]*3[1-7]m\|\e\[[0-9;]*38;5;[0-9]*m'; then
        bad "NO_COLOR: no colour escapes" "$(T capture-pane -p -e -t vl | grep -o $'\e\[[0-9;]*m' | sort | uniq -c)"
    else ok "NO_COLOR: no colour escapes"; fi
else bad "NO_COLOR run started" "$(screen)"; fi

# ------------------------------------------------------------ SIGINT
T send-keys -t vl C-c
if wait_file "$TMP/mono.exit" && [ "$(cat "$TMP/mono.exit")" = 130 ]; then ok "SIGINT exits with 130"; else bad "SIGINT exits with 130" "$(cat "$TMP/mono.exit" "$TMP/mono.err" 2>/dev/null)"; fi
sleep 0.3
if restored "$TMP/mono.stty"; then ok "terminal restored after SIGINT"; else bad "terminal restored after SIGINT" "$(cat "$TMP/mono.stty")"; fi

# ------------------------------------------------------------ --max-frames
start frames --max-frames 45
if wait_file "$TMP/frames.exit" && [ "$(cat "$TMP/frames.exit")" = 0 ]; then ok "--max-frames 45 exits by itself with 0"; else bad "--max-frames 45 exits with 0" "$(cat "$TMP/frames.exit" "$TMP/frames.err" 2>/dev/null)"; fi

# ------------------------------------------------------------ record and replay
# A session recorded through key presses (two Gamma changes, a nu change and a
# clear of the statistics) must replay headless with every hash matching; the
# same file with one hash altered must be refused.
if [ -x "$HEADLESS" ]; then
    start rec --record "$TMP/session.rec" --seed 5 --max-frames 100000
    wait_for 'steps/s' >/dev/null
    sleep 1; T send-keys -t vl 'G'
    wait_for 'Γ 3\.60' >/dev/null; sleep 1; T send-keys -t vl 'c'
    sleep 0.5; T send-keys -t vl 'f'
    wait_for 'ν 29\.0Hz' >/dev/null; sleep 0.5; T send-keys -t vl 'G'
    wait_for 'Γ 3\.70' >/dev/null; sleep 1
    if screen | head -1 | grep -q '\[REC\]'; then ok "status shows [REC] while recording"; else bad "status shows [REC]" "$(screen | head -1)"; fi
    T send-keys -t vl 'q'
    wait_file "$TMP/rec.exit"
    R=$TMP/session.rec
    nh=$(grep -c '^step [0-9]* hash [0-9a-f]\{16\}$' "$R" 2>/dev/null)
    if grep -q '^step [0-9]* param gamma 3.6000000000000001$\|^step [0-9]* param gamma 3.6$' "$R" &&
       grep -q '^step [0-9]* param frequency 29$' "$R" && grep -q '^step [0-9]* clear$' "$R" &&
       grep -q '^end [0-9]* hash [0-9a-f]\{16\}$' "$R" && [ "${nh:-0}" -ge 2 ]; then
        ok "recording holds the key presses, $nh hashes and an end line"
    else
        bad "recording holds the key presses, hashes and an end line" "$(grep -v '^[a-z_]* =\|^\[\|^$\|^#' "$R" 2>/dev/null | head -30)"
    fi
    if (cd "$TMP" && "$HEADLESS" --replay "$R" >"$TMP/replay.out" 2>"$TMP/replay.err") &&
       grep -q "^replay matched $((nh + 1)) hashes" "$TMP/replay.out"; then
        ok "vlayer-headless --replay: all $((nh + 1)) hashes match"
    else
        bad "vlayer-headless --replay: all hashes match" "$(cat "$TMP/replay.out" "$TMP/replay.err")"
    fi
    # negative control: flip the last digit of the second hash line
    awk 'BEGIN { n = 0 } /^step [0-9]+ hash / { n++; if (n == 2) { d = substr($4, 16, 1); $4 = substr($4, 1, 15) (d == "0" ? "1" : "0") } } { print }' "$R" >"$TMP/bad.rec"
    (cd "$TMP" && "$HEADLESS" --replay "$TMP/bad.rec" >"$TMP/bad.out" 2>&1); rc=$?
    if [ $rc = 3 ] && grep -q 'diverged' "$TMP/bad.out"; then ok "an altered hash is caught (status 3)"; else bad "an altered hash is caught (status 3, got $rc)" "$(cat "$TMP/bad.out")"; fi
    # a reset while recording ends that seed's file and goes on in a new one
    start rec2 --record "$TMP/reset.rec" --seed 5 --max-frames 100000
    wait_for 'steps/s' >/dev/null
    sleep 1; T send-keys -t vl 'r'
    wait_for 'reset with seed 6' >/dev/null; sleep 1
    T send-keys -t vl 'q'
    wait_file "$TMP/rec2.exit"
    if grep -q '^seed 5$' "$TMP/reset.rec" 2>/dev/null && grep -q '^end [0-9]* hash ' "$TMP/reset.rec" &&
       grep -q '^seed 6$' "$TMP/reset.rec.2" 2>/dev/null && grep -q '^end [0-9]* hash ' "$TMP/reset.rec.2" &&
       (cd "$TMP" && "$HEADLESS" --replay "$TMP/reset.rec.2" >"$TMP/replay2.out" 2>&1) &&
       (cd "$TMP" && "$HEADLESS" --replay "$TMP/reset.rec" >>"$TMP/replay2.out" 2>&1); then
        ok "a reset while recording: seed 5's file ends, seed 6's goes on in reset.rec.2, both replay"
    else
        bad "a reset while recording: two files that replay" "$(ls "$TMP"; cat "$TMP/replay2.out" 2>/dev/null | tail -5)"
    fi
else
    bad "record and replay: $HEADLESS not built"
fi

# ------------------------------------------------------------ numerical failure
# dt = t_c/2 breaks the health check within a few hundred steps: the TUI must
# show what failed, keep the terminal, and exit 3 with the terminal restored.
start fail --set run.steps_per_contact=2 --max-frames 100000
if wait_for 'the run stopped' && screen | grep -Eq 'numerical failure at step [0-9]+: particle [0-9]+'; then
    ok "numerical failure shown as a message"; else bad "numerical failure shown as a message" "$(screen)"; fi
T send-keys -t vl 'q'
if wait_file "$TMP/fail.exit" && [ "$(cat "$TMP/fail.exit")" = 3 ]; then ok "after a failure q exits with status 3"; else bad "after a failure q exits with 3" "$(cat "$TMP/fail.exit" "$TMP/fail.err" 2>/dev/null)"; fi
sleep 0.3
if restored "$TMP/fail.stty" && grep -q 'numerical failure at step' "$TMP/fail.err"; then ok "terminal restored, failure on stderr"; else bad "terminal restored, failure on stderr" "$(cat "$TMP/fail.stty" "$TMP/fail.err")"; fi

# ------------------------------------------------------------ bad input
if "$BIN" --seed nope >/dev/null 2>"$TMP/bad.err"; then bad "bad --seed rejected"; else
    rc=$?; if [ $rc = 2 ] && grep -q -- '--seed' "$TMP/bad.err"; then ok "bad --seed: status 2 and a message"; else bad "bad --seed: status 2 (got $rc)" "$(cat "$TMP/bad.err")"; fi; fi

echo "tui_test: $passes passed, $fails failed"
[ "$fails" = 0 ]
