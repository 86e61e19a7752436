#!/usr/bin/env bash
# Drives the workbench as a user would, inside a detached tmux session, and checks what the
# screen shows: start, time advancing, pause (and ~no CPU while paused), help and Esc, resizes
# through the compact layout and the too-small notice, quit, and that the terminal came back
# (no alternate screen, canonical mode, the shell prompt answers).
#
# Not part of CI. Needs tmux. Usage: scripts/tmux-smoke.sh [PRESET]
# ARMLAB_BIN overrides the binary (default target/release/armlab, built if missing).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${ARMLAB_BIN:-target/release/armlab}
[ -x "$BIN" ] || cargo build --release
BIN=$(realpath "$BIN")
PRESET=${1:-}
S="armlab-smoke-$$"
fail() { echo "FAIL: $*" >&2; tmux capture-pane -p -t "$S" >&2 || true; tmux kill-session -t "$S" 2>/dev/null || true; exit 1; }
ok() { echo "ok: $*"; }
screen() { tmux capture-pane -p -t "$S"; }
wait_for() { # PATTERN [SECONDS]
    local n=$(( ${2:-5} * 10 ))
    for _ in $(seq "$n"); do
        if screen | grep -q -- "$1"; then return 0; fi
        sleep 0.1
    done
    fail "did not see '$1'"
}
wait_gone() { # PATTERN [SECONDS]
    local n=$(( ${2:-5} * 10 ))
    for _ in $(seq "$n"); do
        if ! screen | grep -q -- "$1"; then return 0; fi
        sleep 0.1
    done
    fail "'$1' did not go away"
}
sim_time() { screen | head -1 | sed -n 's/.*│ t \([0-9.]*\) \/.*/\1/p'; }

tmux new-session -d -s "$S" -x 120 -y 40 "env -i PATH=$PATH HOME=$HOME TERM=screen-256color bash --norc --noprofile"
tmux send-keys -t "$S" "PS1='READY> '; clear" Enter
wait_for "READY>"
tmux send-keys -t "$S" "$BIN tui $PRESET; echo EXIT=\$?" Enter
wait_for "running" 5
ok "started at 120x40"
wait_for "Measures so far"
t1=$(sim_time); sleep 1; t2=$(sim_time)
awk -v a="$t1" -v b="$t2" 'BEGIN { exit !(b > a) }' || fail "time did not advance ($t1 -> $t2)"
ok "simulated time advances ($t1 s -> $t2 s)"

tmux send-keys -t "$S" Space
wait_for "paused"
t1=$(sim_time); sleep 1; t2=$(sim_time)
[ "$t1" = "$t2" ] || fail "time moved while paused ($t1 -> $t2)"
pane=$(tmux display -p -t "$S" '#{pane_pid}')
pid=$(pgrep -P "$pane" armlab || true)
if [ -n "$pid" ] && [ -r "/proc/$pid/stat" ]; then
    cpu() { awk '{ print $14 + $15 }' "/proc/$pid/stat"; }
    c1=$(cpu); sleep 2; c2=$(cpu)
    [ $((c2 - c1)) -le 5 ] || fail "paused workbench used $((c2 - c1)) clock ticks in 2 s"
    ok "paused: time stands still, $((c2 - c1)) CPU ticks in 2 s"
fi

tmux send-keys -t "$S" '?'
wait_for "Keys"
screen | grep -q "close the overlay, else quit" || fail "help does not list Esc"
tmux send-keys -t "$S" Escape
wait_gone "close the overlay, else quit"
screen | grep -q "paused" || fail "Esc on help should close it, not quit"
ok "help opens, Esc closes it"

tmux resize-window -t "$S" -x 80 -y 24
wait_for "Errors │ Rule surface"
ok "80x24: compact tabs"
tmux resize-window -t "$S" -x 50 -y 15
wait_for "terminal too small"
ok "50x15: too-small notice"
tmux resize-window -t "$S" -x 200 -y 50
wait_for "Measures so far"
ok "200x50: full layout"

tmux send-keys -t "$S" q
wait_for "EXIT=0"
[ "$(tmux display -p -t "$S" '#{alternate_on}')" = "0" ] || fail "still on the alternate screen"
tmux send-keys -t "$S" "stty -a | tr ' ' '\n' | grep -x -- '-\?icanon'" Enter
wait_for "^icanon"
tmux send-keys -t "$S" "clear; echo back" Enter
wait_for "^back"
ok "quit: exit 0, terminal restored (main screen, canonical mode, prompt answers)"
tmux kill-session -t "$S"
echo "smoke test passed"
