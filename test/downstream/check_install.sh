#!/usr/bin/env bash
# Installs the built tree into a scratch prefix and builds main.cpp against it with
# CMAKE_PREFIX_PATH only, and again through pkg-config, then runs both. Arguments: build dir,
# scratch dir.
set -euo pipefail
build="$1"
scratch="$2"
rm -rf "$scratch"
cmake --install "$build" --prefix "$scratch/prefix" > /dev/null
cmake -S "$(dirname "$0")" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
  -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$scratch/build" > /dev/null
LD_LIBRARY_PATH="$scratch/prefix/lib:${LD_LIBRARY_PATH:-}" "$scratch/build/downstream"

# The same program through pkg-config.
export PKG_CONFIG_PATH="$scratch/prefix/lib/pkgconfig"
# shellcheck disable=SC2046 # the flags are meant to split
c++ -std=c++17 -O1 "$(dirname "$0")/main.cpp" -o "$scratch/downstream_pc" \
  $(pkg-config --cflags --libs pcl_ipd)
LD_LIBRARY_PATH="$scratch/prefix/lib:${LD_LIBRARY_PATH:-}" "$scratch/downstream_pc"
