#!/usr/bin/env bash
# Issue 27's benchmark: the SAG in the 200 generated rooms of config/benchmarks/sag-rooms.yaml (six categories,
# each its own seeds), on the robot's estimated state. Writes OUT/benchmark.md (per category and overall: the
# success rate with its Wilson interval, the time to grasp, the collisions, the failures by class), OUT/failures.png
# (each failed scene's last moment) and every scene's run folder under OUT/<category>/. 30 scenes took 8 min on
# one job of this 2-core machine, so about 30 min on two; spread it over machines with --shard I/K (each
# category's campaign takes it; docs/campaigns.md) and go on after a stop with --resume.
#   bash scripts/benchmark-rooms.sh [OUT] [JOBS] [extra sag benchmark arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/sag-rooms}
JOBS=${2:-$(nproc)}
SAG=${SAG:-./build/sag}
shift $(( $# > 2 ? 2 : $# ))
"$SAG" benchmark sag-rooms --jobs "$JOBS" --out "$OUT" "$@"
cat "$OUT/benchmark.md"
