#!/usr/bin/env bash
# Installs, builds, and meshes the bundled Stanford bunny into out/bunny_mesh.ply.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh -DPCL_IPD_BUILD_TESTS=OFF
mkdir -p out
./build/apps/pcl_ipd_reconstruct data/bun_zipper.ply out/bunny_mesh.ply "$@"
echo "demo: wrote out/bunny_mesh.ply (view it with: pcl_viewer out/bunny_mesh.ply)"
