#!/usr/bin/env bash
# Installs every build, run and test dependency of sag from Debian 12 packages.
# Nothing is fetched from anywhere but the Debian archive.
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
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
