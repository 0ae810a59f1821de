#!/usr/bin/env bash
# Installs the built tree into a scratch prefix and builds main.cpp against it with
# CMAKE_PREFIX_PATH only, then runs it. Arguments: build dir, scratch dir.
set -euo pipefail
build="$1"
scratch="$2"
rm -rf "$scratch"
cmake --install "$build" --prefix "$scratch/prefix" > /dev/null
cmake -S "$(dirname "$0")" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
  -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$scratch/build" > /dev/null
LD_LIBRARY_PATH="$scratch/prefix/lib:${LD_LIBRARY_PATH:-}" "$scratch/build/downstream"
