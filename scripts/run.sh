#!/usr/bin/env bash
# Fresh machine to a finished run: installs the Debian packages, builds, runs the default scenario.
# Extra arguments go to `sag run` (e.g. scripts/run.sh stand --no-video).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
exec ./build/sag run "$@"
