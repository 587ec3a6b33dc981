#!/usr/bin/env bash
# Installs every build, run and test dependency of sag from Debian 12 packages.
# Nothing is fetched from anywhere but the Debian archive, and the MCAP checker's packages from the npm registry.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
PKGS=(
  build-essential cmake pkg-config
  libmujoco-dev libqhull-dev         # physics + rigid-body dynamics (2.2.2); its CMake config needs qhull headers
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libtinyxml2-dev
  libopencv-dev                      # colour segmentation, image I/O
  libpcl-dev                         # depth segmentation: RANSAC support planes, connected clusters (issue 27)
  libegl-dev libegl-mesa0 libgl-dev libosmesa6-dev libgl1-mesa-dri  # headless rendering
  libglfw3-dev                       # the interactive viewer, sag view
  xvfb xdotool x11-apps imagemagick  # the viewer's test on a virtual X server (tests/viewer_xvfb.sh)
  libgtest-dev libgmock-dev libbenchmark-dev
  libalglib-dev coinor-libipopt-dev libvisp-dev  # test-only oracles (QP, IBVS)
  libzstd-dev liblz4-dev zlib1g-dev  # run.mcap: chunk compression (issue 29)
  libpng-dev                         # run.mcap: the depth images' PNG
  ffmpeg gnuplot-nox                 # video and plots of a run
  parallel                           # campaigns across cores or machines (docs/campaigns.md)
  slurm-wlm munge                    # the Slurm campaign test: a one-node Slurm (tests/slurm_campaign.sh)
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The MCAP checker (tests/mcap/check_mcap.mjs, run by test_mcap_writer): the reference reader @mcap/core, ajv and the
# Foxglove schemas at the versions of its package-lock.json, with the machine's Node.js and npm.
MCAP_DIR="$(cd "$(dirname "$0")/.." && pwd)/tests/mcap"
if [ ! -d "$MCAP_DIR/node_modules/@mcap/core" ]; then
  command -v npm > /dev/null || { echo "install-deps: npm not found (Node.js 20 and npm, for tests/mcap)" >&2; exit 1; }
  echo "install-deps: npm ci in tests/mcap"
  npm ci --prefix "$MCAP_DIR" --no-audit --no-fund
fi
