#!/usr/bin/env bash
# Installs the Debian 12 packages pcl_ipd builds, tests and runs with. Safe to run again.
# Extra package names given as arguments are installed too (scripts/bench.sh adds CGAL).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libpcl-dev pcl-tools        # PCL 1.13 with Eigen, FLANN, Boost and VTK 9
  libgtest-dev python3        # tests (python3: the CLI and viewer checks)
  libbenchmark-dev            # bench/micro: Google Benchmark microbenchmarks and their smoke test
  xvfb xauth                  # pcl_ipd_viewer without a display (--offscreen) and its tests
  clang libclang-rt-14-dev    # the libFuzzer targets (scripts/fuzz.sh)
  pybind11-dev python3-pybind11 python3-numpy python3-pytest  # the Python package (python/)
  python3-open3d              # its Open3D interop and that test
  python3-distributed python3-psutil  # pcl_ipd.distributed: tiled meshing on a Dask cluster
  colcon python3-colcon-cmake python3-colcon-ros python3-colcon-recursive-crawl  # ROS-style
  python3-colcon-package-information python3-colcon-test-result python3-catkin-pkg  # build
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
