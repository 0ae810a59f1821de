#!/usr/bin/env bash
# Packaging checks, the way ROS users build it: package.xml parses with catkin_pkg and its
# version is CMake's, then a colcon workspace builds, tests and reports the package.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"

# Debian's catkin_pkg lives in the system python, whatever python3 is first on PATH.
/usr/bin/python3 - "$repo" <<'PY'
import re, sys
from catkin_pkg.package import parse_package
repo = sys.argv[1]
p = parse_package(repo + "/package.xml")
assert p.package_format == 3, p.package_format
assert p.get_build_type() == "cmake", p.get_build_type()
cmake = open(repo + "/build/CMakeCache.txt").read()
version = re.search(r"CMAKE_PROJECT_VERSION:STATIC=(\S+)", cmake).group(1)
assert version == p.version, (version, p.version)
print("packaging: package.xml parses (format 3, cmake build type), version %s as CMake's" % p.version)
PY

ws="$(mktemp -d "${TMPDIR:-/tmp}/pcl_ipd_ws.XXXXXX")"
trap 'rm -rf "$ws"' EXIT
mkdir -p "$ws/src"
ln -s "$repo" "$ws/src/pcl_ipd"
cd "$ws"
colcon build --cmake-args -DCMAKE_BUILD_TYPE=Release \
  -DPCL_IPD_BUILD_BENCH=OFF > "$ws/build.log" 2>&1 || { tail -40 "$ws/build.log"; exit 1; }
# The Python package is installed with it, and colcon's environment puts it on the path.
(
  set +u
  # shellcheck disable=SC1091
  . "$ws/install/setup.sh"
  cd /
  /usr/bin/python3 -c "
import numpy, pcl_ipd
f, r = pcl_ipd.reconstruct(numpy.random.default_rng(1).normal(size=(500, 3)))
assert r.ok and len(f) > 0, r
print('packaging: import pcl_ipd from the colcon install:', len(f), 'faces,', pcl_ipd.__file__)"
  # The Dask command, installed beside the programs, finds the package under its own prefix.
  pcl_ipd_dask --help > /dev/null
  echo "packaging: pcl_ipd_dask from the colcon install: $(command -v pcl_ipd_dask)"
)
colcon test --ctest-args -j"$(nproc)" > "$ws/test.log" 2>&1 || { tail -40 "$ws/test.log"; exit 1; }
colcon test-result --all
echo "packaging: colcon build, test and test-result passed"
