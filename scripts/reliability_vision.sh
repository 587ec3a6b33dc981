#!/usr/bin/env bash
# The camera-fault and SAG campaigns behind docs/reliability.md (issue 11), the second half of
# scripts/reliability.sh: the same `sag campaign` form on the scenarios that use the camera.
#   bash scripts/reliability_vision.sh [OUT] [JOBS] [PART...]   (OUT default runs/reliability-vision;
#                                                   PART: servo, sag, model, sagfaults; default servo sag)
# Every campaign runs with --resume: the same command again goes on where a stopped one ended (a campaign's
# finished trials are kept; docs/campaigns.md).
# servo: `visual-servo-trot` for 8 s (the trot from 1.6-2.4 s, drawn: a whole 1.3 Hz cycle of gait phase;
#   depth noise 0.5-2x drawn), 50 seeds per camera fault and level; success = its checks (the bottle seen in
#   every delivered frame with |e| < 0.15, tilt < 5 deg) and no fall, trip or MuJoCo warning. About 6 min per
#   level here (14 s per run on one core).
# sag: `sag-bottle` with 20% frame drops + 100 ms extra latency (the issue's test), 50 seeds, heading +-30 deg
#   and depth noise drawn as in scripts/ablation.sh; about 30 min here.
# model: `visual-servo-trot` with each model mismatch of scripts/reliability.sh, the payload at 0.1 kg (the
#   paper's 50 N/m Shelbow sags m g / K: docs/reliability.md), and all of them at once; about 45 min here.
# sagfaults: SAG success under every fault and level of scripts/reliability.sh and the camera faults of `servo`:
#   `sag-bottle`, 50 seeds each, heading and depth noise drawn as in `sag`; a fault with an onset strikes at
#   t = 15 s, while the robot walks to the bottle (Search ~0-7 s, Approach ~7-19 s, Grasp ~19-35 s). About
#   20 s of this machine per trial on 2 jobs (a trial is ~40 s simulated): ~9 h for the 32 levels (1600 runs).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/reliability-vision}
JOBS=${2:-$(nproc)}
shift $(( $# >= 2 ? 2 : $# ))
PARTS=("$@")
[ ${#PARTS[@]} -eq 0 ] && PARTS=(servo sag)
SAG=${SAG:-./build/sag}
SERVO=(--trials 50 --jobs "$JOBS" --seed 0 --duration 8
       --randomize locomotion.gait.start_s=1.6:2.4 --randomize camera.depth_noise_scale=0.5:2)
servo() {  # NAME ARGS...: one campaign of visual-servo-trot into OUT/NAME
  local name=$1
  shift
  "$SAG" campaign visual-servo-trot "${SERVO[@]}" "$@" --resume --out "$OUT/$name"
}
SAGB=(--trials 50 --jobs "$JOBS" --seed 0 --randomize robot.base_yaw_deg=-30:30
      --randomize camera.depth_noise_scale=0.5:2)
sagb() {  # NAME ARGS...: one campaign of sag-bottle into OUT/NAME
  local name=$1
  shift
  "$SAG" campaign sag-bottle "${SAGB[@]}" "$@" --resume --out "$OUT/$name"
}
for part in "${PARTS[@]}"; do
  case $part in
    servo)
      servo camera-drops --compare faults.camera.drop_probability=0.0,0.2,0.5   # 0.0: the fault-free baseline
      servo camera-latency --compare faults.camera.latency_s=0.1,0.15
      servo camera-drops-latency --set faults.camera.drop_probability=0.2 --set faults.camera.latency_s=0.1
      servo camera-depth-holes --set faults.camera.depth_hole_fraction=0.2 --set faults.camera.depth_hole_radius_px=3
      # A blue crate (0.25 m, the bottle's colour) on the floor 0.7 m left of and behind the bottle, in view.
      servo camera-distractor --set objects.distractor_enabled=true --set "objects.distractor_position=[2.4,0.4,0.125]"
      ;;
    sag)
      sagb sag-drops-latency --set faults.camera.drop_probability=0.2 --set faults.camera.latency_s=0.1
      ;;
    sagfaults)  # in the order of scripts/reliability.sh; the baseline first
      sagb sag-model-trunk-mass --compare faults.model.trunk_mass_scale=1.0,0.9,1.1   # 1.0: the fault-free baseline
      sagb sag-model-trunk-inertia --compare faults.model.trunk_inertia_scale=0.9,1.1
      sagb sag-model-com-x --set "faults.model.com_offset_m=[0.02,0,0]"
      sagb sag-model-com-y --set "faults.model.com_offset_m=[0,0.02,0]"
      sagb sag-model-payload --set faults.model.arm_payload_kg=0.1   # the vision level (docs/reliability.md)
      sagb sag-model-legs --compare faults.model.leg_mass_scale=0.9,1.1
      sagb sag-model-all --set faults.model.trunk_mass_scale=1.1 --set faults.model.trunk_inertia_scale=0.9 \
          --set "faults.model.com_offset_m=[0.02,0,0]" --set faults.model.leg_mass_scale=1.1 \
          --set faults.model.arm_payload_kg=0.1
      sagb sag-state-noise --set faults.state.noise=true
      sagb sag-state-noise-bias --set faults.state.noise=true --set "faults.state.accel_bias_mps2=[0.2,0.2,0]" \
          --set faults.state.q_bias_rad=0.01
      sagb sag-state-stuck-knee --set faults.state.stuck_channel=LF_KFE --set faults.state.stuck_start_s=15 \
          --set faults.state.stuck_ticks=100
      sagb sag-state-nan-encoder --set faults.state.dropout_channel=LF_HFE \
          --set faults.state.dropout_start_s=15 --set faults.state.dropout_ticks=10
      sagb sag-actuator-delay --compare faults.actuator.delay_ticks=1,3,5
      sagb sag-actuator-weak-knee --set faults.actuator.scale_joint=LF_KFE --set faults.actuator.scale=0.5
      sagb sag-actuator-limp-knee --set faults.actuator.limp_joint=LF_KFE --set faults.actuator.limp_start_s=15
      for v in 0.25 0.5 1.0; do
        sagb "sag-world-kick-$v" --set "faults.world.kicks=[{start_s: 15.0, delta_v_mps: [0, $v, 0]}]"
      done
      sagb sag-world-friction --compare faults.world.floor_friction=0.4,0.6,1.2
      sagb sag-camera-drops --compare faults.camera.drop_probability=0.2,0.5
      sagb sag-camera-latency --compare faults.camera.latency_s=0.1,0.15
      sagb sag-camera-depth-holes --set faults.camera.depth_hole_fraction=0.2 --set faults.camera.depth_hole_radius_px=3
      # The blue crate on the floor 2 m away at 60 deg, in the Search's path before the bottle at 120 deg
      # (SagDistractor.ABlueCrateInTheSearchPathIsNotTakenForTheBottle).
      sagb sag-camera-distractor --set objects.distractor_enabled=true \
          --set "objects.distractor_position=[1.0,1.732,0.125]"
      ;;
    model)
      servo model-trunk-mass --compare faults.model.trunk_mass_scale=0.9,1.1
      servo model-trunk-inertia --compare faults.model.trunk_inertia_scale=0.9,1.1
      servo model-com-x --set "faults.model.com_offset_m=[0.02,0,0]"
      servo model-legs --compare faults.model.leg_mass_scale=0.9,1.1
      servo model-payload --set faults.model.arm_payload_kg=0.1
      servo model-all --set faults.model.trunk_mass_scale=1.1 --set faults.model.trunk_inertia_scale=0.9 \
          --set "faults.model.com_offset_m=[0.02,0,0]" --set faults.model.leg_mass_scale=1.1 \
          --set faults.model.arm_payload_kg=0.1
      ;;
    *) echo "reliability_vision.sh: unknown part '$part' (expected servo, sag, model or sagfaults)" >&2; exit 2 ;;
  esac
done
python3 scripts/reliability_table.py "$OUT" --vision > "$OUT/reliability.md"
cat "$OUT/reliability.md"
