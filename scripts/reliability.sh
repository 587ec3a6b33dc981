#!/usr/bin/env bash
# The campaigns behind docs/reliability.md (issue 11): survival under each injected fault (config/defaults.yaml,
# faults.*) and level, 50 seeds each, then the table (scripts/reliability_table.py).
#   bash scripts/reliability.sh [OUT] [JOBS]          (OUT default runs/reliability; JOBS default nproc)
# Survival: `trot-in-place` for 10 s (camera off: it plays no part in standing up), the fault from t = 3 s where it
# has an onset; per seed the trot's start (0.3-1.1 s: the gait phase when the fault strikes, a whole 1.3 Hz cycle)
# and the robot's heading (so a world-frame kick strikes from any side of the trunk) are drawn, and every noise
# draw differs. Success = the scenario's checks (tilt < 5 deg, drift < 0.3 m) and no fall, supervisor trip or
# MuJoCo warning. About 25 minutes on this 2-core machine (1350 runs of 2 s).
# The camera faults and SAG success per fault are further campaigns of the same form on visual-servo-trot and
# sag-bottle (about 1 h per level at 50 seeds there: 77 s per sag-bottle run); see docs/reliability.md.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/reliability}
JOBS=${2:-$(nproc)}
SAG=${SAG:-./build/sag}
BASE=(--trials 50 --jobs "$JOBS" --seed 0 --duration 10 --set camera.enabled=false
      --randomize locomotion.gait.start_s=0.3:1.1 --randomize robot.base_yaw_deg=-180:180)
camp() {  # NAME ARGS...: one campaign of trot-in-place into OUT/NAME
  local name=$1
  shift
  "$SAG" campaign trot-in-place "${BASE[@]}" "$@" --resume --out "$OUT/$name"
}

# Model mismatch: the world's robot differs, the controller's model stays nominal.
camp model-trunk-mass --compare faults.model.trunk_mass_scale=1.0,0.9,1.1   # 1.0: the fault-free baseline
camp model-trunk-inertia --compare faults.model.trunk_inertia_scale=0.9,1.1
camp model-com-x --set "faults.model.com_offset_m=[0.02,0,0]"
camp model-com-y --set "faults.model.com_offset_m=[0,0.02,0]"
camp model-payload --compare faults.model.arm_payload_kg=1,2
camp model-legs --compare faults.model.leg_mass_scale=0.9,1.1
camp model-all --set faults.model.trunk_mass_scale=1.1 --set faults.model.leg_mass_scale=1.1 \
    --set faults.model.arm_payload_kg=2 --set "faults.model.com_offset_m=[0.02,0,0]"
# State estimation.
camp state-noise --set faults.state.noise=true
camp state-noise-bias --set faults.state.noise=true --set "faults.state.accel_bias_mps2=[0.2,0.2,0]" \
    --set faults.state.q_bias_rad=0.01
camp state-stuck-knee --set faults.state.stuck_channel=LF_KFE --set faults.state.stuck_start_s=3 \
    --set faults.state.stuck_ticks=100
camp state-nan-encoder --set faults.state.dropout_channel=LF_HFE --set faults.state.dropout_start_s=3 \
    --set faults.state.dropout_ticks=10
# Actuators.
camp actuator-delay --compare faults.actuator.delay_ticks=1,3,5
camp actuator-weak-knee --set faults.actuator.scale_joint=LF_KFE --set faults.actuator.scale=0.5
camp actuator-limp-knee --set faults.actuator.limp_joint=LF_KFE --set faults.actuator.limp_start_s=3
# World: lateral velocity kicks of the trunk (about 35 / 70 / 140 N s) and the floor's friction.
for v in 0.25 0.5 1.0; do
  camp "world-kick-$v" --set "faults.world.kicks=[{start_s: 3.0, delta_v_mps: [0, $v, 0]}]"
done
camp world-friction --compare faults.world.floor_friction=0.4,0.6,1.2

python3 scripts/reliability_table.py "$OUT" > "$OUT/reliability.md"
cat "$OUT/reliability.md"
