#!/usr/bin/env bash
# Fresh machine to a tested build: installs the Debian packages, builds, runs every test under ctest,
# then runs each benchmark briefly (the numbers are reported, not asserted).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2 --timeout 900
for b in build/bench/bench_*; do
  [ -x "$b" ] || continue
  echo "== $(basename "$b") (brief)"
  "$b" --benchmark_min_time=0.05 2>&1 | tail -n +4
done
