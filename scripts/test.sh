#!/usr/bin/env bash
# Installs, builds everything, and runs the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh -DPCL_IPD_BUILD_TESTS=ON
ctest --test-dir build --output-on-failure -j"$(nproc)"
bash scripts/check_packaging.sh
