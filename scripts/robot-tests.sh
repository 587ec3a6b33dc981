#!/usr/bin/env bash
# The paper robot's scenario tests on another robot (issue 28): every test_scenario_* executable's tests with
# SAG_TEST_ROBOT set (tests/support/test_robot.h), two at a time; a summary of what failed at the end.
# ctest runs the same on every robot (ctest -L robot: stand, locomotion, vision, grasp, experiments, sag, faults,
# mcap); this adds rooms and benchmark (`sag benchmark --robot`), left out of CI for their time.
# Usage: scripts/robot-tests.sh ROBOT [TEST_FILE ...]   e.g. scripts/robot-tests.sh b1_z1 sag
set -euo pipefail
cd "$(dirname "$0")/.."
robot=${1:?usage: scripts/robot-tests.sh ROBOT [TEST_FILE ...] (a folder of robots/)}
shift
[ -f "robots/$robot/robot.yaml" ] || { echo "robot-tests: no robots/$robot/robot.yaml" >&2; exit 2; }
files=("$@")
[ ${#files[@]} -gt 0 ] || files=(stand locomotion vision grasp experiments sag faults mcap rooms benchmark)
out=runs/robot-tests-$robot
mkdir -p "$out"
for f in "${files[@]}"; do
  [ -x "build/tests/test_scenario_$f" ] || { echo "robot-tests: no build/tests/test_scenario_$f (bash scripts/build.sh)" >&2; exit 2; }
done
printf '%s\n' "${files[@]}" | SAG_TEST_ROBOT=$robot parallel -j2 --line-buffer \
  "build/tests/test_scenario_{} > $out/{}.log 2>&1 && echo '{}: passed' || echo '{}: FAILED (see $out/{}.log)'"
logs=()
for f in "${files[@]}"; do logs+=("$out/$f.log"); done
failed=$(grep -h '^\[  FAILED  \] [A-Za-z]' "${logs[@]}" | grep -v ' ms)$' | sort -u || true)
echo "== failed on $robot: ${failed:-(none)}"
[ -z "$failed" ]
