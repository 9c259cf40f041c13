#!/usr/bin/env bash
# Installs what uvswarm needs to build and test, from Debian's packages only (Debian 12).
# Idempotent: installs only what is missing, and does nothing when all is there.
# Runs as root, or through sudo.
set -euo pipefail

packages=(
  g++ make cmake ninja-build pkg-config   # toolchain
  libeigen3-dev                           # linear algebra
  libspectra-dev                          # sparse eigenvalues (algebraic connectivity of large swarms)
  libyaml-cpp-dev                         # scenario files
  nlohmann-json3-dev                      # summary.json
  libcli11-dev                            # command line
  libopencv-dev                           # image files for uvdar-detect
  libgtest-dev libgmock-dev               # tests
  clang libclang-rt-14-dev                # the fuzz targets (libFuzzer, tests/fuzz)
  libbenchmark-dev                        # benchmarks
  python3-matplotlib                      # figures (make figures), run by /usr/bin/python3
  slurm-wlm munge                         # tools/slurm/'s test: a single-node Slurm on loopback
  chromium                                # the replay viewer's browser test (playwright-core drives it)
  # ROS 1 (issue 19; docs/ros.md), Debian's own packages, no ROS apt repository: roscpp 1.15, rosbag,
  # roslaunch and roscore (python3-roslaunch) with rosmaster, the message headers the nodes use,
  # genmsg/gencpp for mrs_msgs and uvdar_core, and the .msg definitions gencpp reads nested types from
  libroscpp-dev librosbag-dev python3-rosbag python3-roslaunch python3-rosmaster
  libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev libnav-msgs-dev libvisualization-msgs-dev libtf2-msgs-dev
  python3-genmsg python3-gencpp ros-std-msgs ros-geometry-msgs ros-sensor-msgs ros-nav-msgs ros-visualization-msgs
)
# The web viewer's npm packages (three.js, playwright-core) need Node.js and npm: Debian's, unless a
# Node.js with npm is already installed (another vendor's nodejs package conflicts with Debian's npm).
if ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}" >&2
if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  echo "install-deps: need root to install: ${missing[*]}" >&2
  echo "  run as root: apt-get install -y ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
