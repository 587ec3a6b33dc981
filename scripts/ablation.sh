#!/usr/bin/env bash
# The campaigns behind docs/results.md (campaigns) (issue 10): the arm ablation on `disturbance` and `throw`
# (20 seeds x 3 arms each, the same seeds under each arm) and `sag-bottle` over 50 seeds. Each prints its
# table (campaign.md) and leaves every trial's run folder under OUT (default runs/). About 12 min on this
# 2-core machine (measured at commit 36b3833); spread it with --shard (docs/campaigns.md).
#   bash scripts/ablation.sh [OUT] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs}
JOBS=${2:-$(nproc)}
SAG=${SAG:-./build/sag}
ARMS=(--compare arm.mode=impedance,full_arm_ibvs,velocity)

# Sec. V-A: the person's push, its size and spring drawn per seed (the same draws under each arm).
"$SAG" campaign disturbance --trials 20 --jobs "$JOBS" --seed 0 \
    --randomize person_push.distance_m=0.08:0.12 --randomize person_push.stiffness=1500:2500 \
    "${ARMS[@]}" --out "$OUT/ablation-disturbance"

# Sec. V-C, the flight and the catch (8 s: the throw starts at 2.8-3.4 s, drawn per seed); success = the
# bottle in every frame delivered after vision.metrics_start_s, |e| <= success.max_feature_err, no fall.
# The paper's law (add --set vision.target_feedforward=true for the feed-forward of docs/scenes.md, Moving targets).
THROW=(--trials 20 --jobs "$JOBS" --seed 0 --duration 8 --randomize throws.start_s=2.8:3.4
       --set "success.checks=[tilt,in_view]" "${ARMS[@]}")
"$SAG" campaign throw "${THROW[@]}" --out "$OUT/ablation-throw"

# Sec. V-B: SAG of the bottle out of view, 50 seeds: the robot's heading (so where the bottle is, out of view)
# and the depth noise drawn per seed, the camera's noise and drops differing too.
"$SAG" campaign sag-bottle --trials 50 --jobs "$JOBS" --seed 0 \
    --randomize robot.base_yaw_deg=-30:30 --randomize camera.depth_noise_scale=0.5:2 --out "$OUT/sag-bottle-50"

for d in ablation-disturbance ablation-throw sag-bottle-50; do
  echo "== $OUT/$d/campaign.md"
  cat "$OUT/$d/campaign.md"
done
