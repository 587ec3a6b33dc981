#!/usr/bin/env bash
# `sag view` as a person would use it, on a virtual X server: start the trot, walk forward with the up arrow,
# push the trunk with Ctrl + right drag, look at the screenshots. The viewer reports its state once a second
# (--state-file, JSON); the checks read it:
#   (a) the robot walks forward after the up-arrow presses;   (b) a key press changes the base command;
#   (c) the push applies a force and moves the trunk, continuously (no teleport: the largest one-tick step of the
#       base stays small, and so does the distance between reports);
#   (d) the screenshot shows the camera inset (its white frame, an image inside);
#   (e) without a display, `sag view` exits 2 and says how to run it under Xvfb.
# Usage: viewer_xvfb.sh SAG_BINARY [KEEP_DIR]   (KEEP_DIR: where the screenshots and state files are kept)
# About 90 s on an idle 2-core machine (the viewer in slow motion, real-time factor 0.1-0.2 under Xvfb's llvmpipe);
# the waits allow a machine loaded by other jobs to take longer. Exit 77 (skipped) when Xvfb, xdotool, xwd or ImageMagick's convert is missing.
set -u
SAG=${1:?usage: viewer_xvfb.sh SAG_BINARY [KEEP_DIR]}
for tool in Xvfb xdotool xwd convert; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "SKIP: $tool is missing (Debian: apt-get install xvfb xdotool x11-apps imagemagick)"
    exit 77
  fi
done
WORK=${2:-$(mktemp -d /tmp/sag_viewer_test.XXXXXX)}
mkdir -p "$WORK"
STATE=$WORK/state.json
W=960 H=600
XPID="" VPID=""
cleanup() {
  [ -n "$VPID" ] && kill "$VPID" 2>/dev/null && wait "$VPID" 2>/dev/null
  [ -n "$XPID" ] && kill "$XPID" 2>/dev/null && wait "$XPID" 2>/dev/null
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  [ -f "$WORK/viewer.log" ] && { echo "--- viewer output"; tail -20 "$WORK/viewer.log"; }
  [ -f "$STATE" ] && { echo "--- last state"; cat "$STATE"; }
  exit 1
}
# A field of the state file (python3's json: no jq needed).
field() { python3 -c "import json,sys; v=json.load(open('$STATE'))$1; print(v)" 2>/dev/null; }
sim_time() { field "['t_s']"; }
# Waits until the simulated time passes $1 (at most $2 wall seconds).
wait_sim() {
  local until=$1 limit=$2 start=$SECONDS
  while [ $((SECONDS - start)) -lt "$limit" ]; do
    local t; t=$(sim_time)
    if [ -n "$t" ] && python3 -c "import sys; sys.exit(0 if $t >= $until else 1)"; then return 0; fi
    kill -0 "$VPID" 2>/dev/null || fail "the viewer exited"
    sleep 0.5
  done
  return 1
}
shot() { xwd -root -silent -display ":$D" | convert xwd:- "$WORK/$1.png" || fail "screenshot $1"; }
# mean and standard deviation (0..1) of a region WxH+X+Y of a screenshot
stats() { convert "$WORK/$1.png" -crop "$2" +repage -colorspace Gray -format "%[fx:mean] %[fx:standard_deviation]" info:; }

# (e) No display: exit code 2 and a message that names Xvfb.
msg=$(env -u DISPLAY "$SAG" view stand 2>&1); rc=$?
if grep -q "built without GLFW" <<<"$msg"; then echo "SKIP: $msg"; exit 77; fi
[ "$rc" -eq 2 ] || fail "(e) without DISPLAY: exit code $rc, expected 2 ($msg)"
grep -q "no display" <<<"$msg" && grep -q "xvfb-run" <<<"$msg" || fail "(e) without DISPLAY: message '$msg'"
echo "(e) no display: exit 2, '$msg'"

# A free display number.
D=""
for n in $(seq 90 160); do
  if [ ! -e "/tmp/.X11-unix/X$n" ] && [ ! -e "/tmp/.X$n-lock" ]; then D=$n; break; fi
done
[ -n "$D" ] || fail "no free X display number in 90..160"
Xvfb ":$D" -screen 0 ${W}x${H}x24 -nolisten tcp >"$WORK/xvfb.log" 2>&1 &
XPID=$!
for _ in $(seq 50); do xdotool getdisplaygeometry --display ":$D" >/dev/null 2>&1 && break; sleep 0.2; done
export DISPLAY=":$D"
xdotool getdisplaygeometry >/dev/null 2>&1 || fail "Xvfb did not start on :$D ($(cat "$WORK/xvfb.log"))"

# The stool (and its bottle) 1.6 m ahead of the robot, moved to the side so that the walk does not end on it.
nice -n 5 "$SAG" view trot-in-place --set "objects.stool_position=[1.8, 1.2]" \
  --set "objects.bottle_position=[1.8, 1.2, 0.6]" --state-file "$STATE" --width $W --height $H --fps 10 \
  >"$WORK/viewer.log" 2>&1 &
VPID=$!
start=$SECONDS
until [ -f "$STATE" ]; do
  kill -0 "$VPID" 2>/dev/null || fail "the viewer exited before its first report"
  [ $((SECONDS - start)) -lt 30 ] || fail "no state file after 30 s"
  sleep 0.5
done
WID=$(xdotool search --sync --name "sag view" | head -1)
xdotool windowfocus "$WID" 2>/dev/null || true  # no window manager: focus by hand
wait_sim 1.0 60 || fail "the simulation did not reach 1 s in 60 s"

# (b) and (a): the trot, then three presses of the up arrow.
xdotool key t
wait_sim "$(python3 -c "print($(sim_time) + 1.0)")" 60 || fail "no progress after T"
[ "$(field "['trot']")" = True ] || fail "(b) T did not start the trot"
x0=$(field "['base_pos'][0]")
vx0=$(field "['base_cmd']['vx']")
for _ in 1 2 3; do xdotool key Up; sleep 0.3; done
sleep 1.5
vx=$(field "['base_cmd']['vx']")
python3 -c "import sys; sys.exit(0 if abs($vx - $vx0 - 0.3) < 1e-6 else 1)" ||
  fail "(b) three up-arrow presses: base command vx $vx0 -> $vx, expected +0.3 m/s"
echo "(b) three up-arrow presses: base command vx $vx0 -> $vx m/s"
t1=$(sim_time)
wait_sim "$(python3 -c "print($t1 + 3.0)")" 90 || echo "note: less than 3 s simulated in 90 s (a loaded machine)"
shot walking
x1=$(field "['base_pos'][0]")
t2=$(sim_time)
python3 -c "import sys; sys.exit(0 if $x1 - $x0 > 0.1 else 1)" || fail "(a) the base moved $x0 -> $x1 m in x"
echo "(a) walked $(python3 -c "print(round($x1 - $x0, 3))") m forward (x $x0 -> $x1) in $(python3 -c "print(round($t2 - $t1, 2))") s simulated after the presses; real-time factor $(field "['real_time_factor']")"
xdotool key x  # stop
wait_sim "$(python3 -c "print($(sim_time) + 1.0)")" 15 || true

# (c) The push: select the trunk (double-click at the centre: the camera follows the trunk), then Ctrl + right
# drag a few centimetres to the side for a few seconds (MuJoCo's spring: ~12.7 kN/m on the trunk).
read -r cx cy < <(python3 -c "print($W // 2, $H // 2)")
xdotool mousemove "$cx" "$cy"
sleep 0.3
xdotool click --repeat 2 --delay 80 1
sleep 1.5
sel=$(field "['selected_body']")
[ -n "$sel" ] || fail "(c) a double-click at the window's centre selected no body"
p0=$(field "['base_pos']")
tp0=$(sim_time)
xdotool keydown ctrl
xdotool mousedown 3
for dx in 5 10 15 20; do xdotool mousemove "$((cx + dx))" "$cy"; sleep 0.2; done
# Held for 2.5 s of simulated time, whatever the wall time that takes on a loaded machine (slow motion).
wait_sim "$(python3 -c "print($tp0 + 1.2)")" 120 || true
pushmax=$(field "['push_max_n']")
wait_sim "$(python3 -c "print($tp0 + 2.5)")" 120 || true
# Where the push has taken the trunk (read before the release: the trot walks it back afterwards).
sleep 1.1
p1=$(field "['base_pos']")
tp1=$(sim_time)
xdotool mouseup 3
xdotool keyup ctrl
sleep 1.5
shot pushed
imp=$(field "['push_impulse_ns']")
step=$(field "['max_tick_step_m']")
python3 - "$p0" "$p1" "$pushmax" "$imp" "$step" "$tp0" "$tp1" <<'EOF' || fail "(c) the push"
import json, math, sys
p0, p1 = json.loads(sys.argv[1]), json.loads(sys.argv[2])
fmax, imp, step, t0, t1 = map(float, sys.argv[3:8])
d = math.dist(p0[:2], p1[:2])
print(f"(c) push on the selected body: peak {fmax:.0f} N (sampled), impulse {imp:.1f} N s, trunk moved {d:.3f} m "
      f"in {t1 - t0:.2f} s simulated; largest one-tick base step {1000 * step:.2f} mm")
ok = imp > 5 and d > 0.03 and step < 0.01 and d < 3.0 * max(t1 - t0, 0.1)
sys.exit(0 if ok else 1)
EOF
[ "$(field "['push_active']")" = False ] || fail "(c) the push is still active after the mouse was released"

# (d) The inset (top right): a white frame around an image.
ih=$((H / 3)) iw=$((H / 3 * 4 / 3))
read -r fmean _ < <(stats pushed "2x$ih+$((W - iw - 10))+$((10 + 2))")
read -r imean istd < <(stats pushed "${iw}x$ih+$((W - iw - 8))+8")
echo "(d) inset: frame mean $fmean (1 = white), image mean $imean, standard deviation $istd"
python3 -c "import sys; sys.exit(0 if $fmean > 0.95 and $istd > 0.02 and 0.02 < $imean < 0.98 else 1)" ||
  fail "(d) no camera inset in the screenshot"
xdotool key c
sleep 1.5
shot no_inset
read -r fmean2 _ < <(stats no_inset "2x$ih+$((W - iw - 10))+$((10 + 2))")
python3 -c "import sys; sys.exit(0 if $fmean2 < 0.95 else 1)" || fail "(d) 'C' did not hide the inset"
echo "(d) C hides it: frame column mean $fmean2"
kill -0 "$VPID" 2>/dev/null || fail "the viewer exited during the test"
xdotool key Escape
for _ in $(seq 20); do kill -0 "$VPID" 2>/dev/null || break; sleep 0.25; done
if kill -0 "$VPID" 2>/dev/null; then fail "Esc did not close the viewer"; fi
wait "$VPID"; rc=$?
VPID=""
[ "$rc" -eq 0 ] || fail "the viewer exited with $rc"
echo "PASS ($SECONDS s; screenshots in $WORK)"
