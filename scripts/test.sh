#!/usr/bin/env bash
# Installs, builds everything, and runs the test suite: in release (with the fuzz campaign),
# as a colcon package, again under AddressSanitizer + UBSan, and the libFuzzer targets for a
# fixed time.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh -DPCL_IPD_BUILD_TESTS=ON
ctest --test-dir build --output-on-failure -j"$(nproc)"
bash scripts/check_packaging.sh
bash scripts/sanitize.sh
bash scripts/fuzz.sh "${PCL_IPD_FUZZ_SECONDS:-60}"
