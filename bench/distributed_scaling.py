#!/usr/bin/python3
"""Prints the tables of docs/scaling.md: pcl_ipd_dask on LocalClusters of 1 and 2 workers.

    PYTHONPATH=build/python/stage /usr/bin/python3 bench/distributed_scaling.py \
        --check-mesh build/test/support/pcl_ipd_check_mesh --points 20000000 --dir /tmp/scaling

Writes a random torus of --points points (unless the file is there), meshes it on 2 and on 1
worker with --slab-points, checks that the two outputs are the same bytes, and prints wall
time, task time, peak memory per worker and bytes moved; with --memory, also the peak per worker
for other cloud and slab sizes. Each run is its own process.
"""

import argparse
import filecmp
import json
import os
import subprocess
import sys
import time


def run(scheduler, slab_points, cloud, out, report):
    t = time.monotonic()
    subprocess.run([sys.executable, "-m", "pcl_ipd.dask_cli", "--scheduler", scheduler,
                    "--slab-points", str(slab_points), "--quiet", "--report", report, cloud, out],
                   check=True, stdout=subprocess.DEVNULL)
    wall = time.monotonic() - t
    with open(report) as f:
        r = json.load(f)
    slabs = [x for x in r["tasks"] if x["kind"] == "slab"]
    seams = [x for x in r["tasks"] if x["kind"] == "seam"]
    return dict(wall=wall, slabs=r["slabs"], largest=max(x["loaded"] for x in slabs),
                slab_s=sum(x["seconds"] for x in slabs), seam_s=sum(x["seconds"] for x in seams),
                peak=max(x["peak_bytes"] for x in r["tasks"]) / 2**20,
                rims=r["rim_bytes"] / 2**20, gathered=r["gathered_bytes"] / 2**20,
                triangles=r["triangles"])


def torus(check_mesh, n, path):
    if not os.path.exists(path):
        subprocess.run([check_mesh, "--write", "torus", str(n), "random", path], check=True)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check-mesh", required=True, help="pcl_ipd_check_mesh, to write the cloud")
    ap.add_argument("--points", type=int, default=20_000_000)
    ap.add_argument("--slab-points", type=int, default=1_000_000)
    ap.add_argument("--dir", default="/tmp/pcl_ipd_scaling")
    ap.add_argument("--memory", action="store_true", help="also the memory table")
    a = ap.parse_args()
    os.makedirs(a.dir, exist_ok=True)
    cloud = torus(a.check_mesh, a.points, os.path.join(a.dir, f"torus{a.points}.ply"))
    rows = {}
    for w in (2, 1):
        rows[w] = run(f"local:{w}", a.slab_points, cloud, os.path.join(a.dir, f"out{w}.ply"),
                      os.path.join(a.dir, f"report{w}.json"))
    same = filecmp.cmp(os.path.join(a.dir, "out1.ply"), os.path.join(a.dir, "out2.ply"),
                       shallow=False)
    print(f"{a.points} points, slabs of {a.slab_points}: {rows[2]['slabs']} slabs, "
          f"{rows[2]['triangles']} triangles; 1 and 2 workers {'the same' if same else 'DIFFER'}")
    print("| workers | wall | slab tasks | seam tasks | peak per worker | rims | faces gathered |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for w, r in rows.items():
        print(f"| {w} | {r['wall']:.1f} s | {r['slab_s']:.0f} s | {r['seam_s']:.0f} s | "
              f"{r['peak']:.0f} MiB | {r['rims']:.1f} MiB | {r['gathered']:.0f} MiB |")
    print(f"speed-up 2 over 1 worker: {rows[1]['wall'] / rows[2]['wall']:.2f}x")
    if a.memory:
        print("| cloud | slab points | slabs | largest slab | peak per worker | wall |")
        print("|---:|---:|---:|---:|---:|---:|")
        for n, sp in ((2_000_000, 1_000_000), (5_000_000, 1_000_000), (5_000_000, 250_000),
                      (5_000_000, 500_000), (5_000_000, 2_000_000)):
            c = torus(a.check_mesh, n, os.path.join(a.dir, f"torus{n}.ply"))
            r = run("local:2", sp, c, os.path.join(a.dir, "m.ply"), os.path.join(a.dir, "m.json"))
            print(f"| {n} | {sp} | {r['slabs']} | {r['largest']} | {r['peak']:.0f} MiB | "
                  f"{r['wall']:.1f} s |")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
