#!/usr/bin/env bash
# What run.mcap costs a run: the real-time factor of `sag run SCENARIO` with and without it (--no-mcap), in
# interleaved rounds (with, without, with, ...: this machine's speed drifts by a third, a ratio of neighbours
# does not), the video and the camera on as in a default run, the plots off (they come after the loop).
# Prints each round's two real-time factors and their ratio, then the median ratio (issue 29: >= 0.90).
#   bench/mcap_overhead.sh [ROUNDS] [SCENARIO] [DURATION_S]     (default 5 sag-bottle 20)
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-5}
SCENARIO=${2:-sag-bottle}
DURATION=${3:-20}
SAG=${SAG:-./build/sag}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
rtf() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['real_time_factor'])" "$1/summary.json"; }
ratios=()
for i in $(seq 1 "$ROUNDS"); do
  "$SAG" run "$SCENARIO" --duration "$DURATION" --no-plots --out "$OUT/with" > /dev/null 2>&1 || true
  "$SAG" run "$SCENARIO" --duration "$DURATION" --no-plots --no-mcap --out "$OUT/without" > /dev/null 2>&1 || true
  a=$(rtf "$OUT/with")
  b=$(rtf "$OUT/without")
  r=$(python3 -c "print(f'{$a / $b:.3f}')")
  ratios+=("$r")
  echo "round $i: real-time factor $a with run.mcap, $b without: ratio $r"
done
python3 -c "import statistics,sys; print('median ratio', statistics.median(map(float, sys.argv[1:])))" "${ratios[@]}"
