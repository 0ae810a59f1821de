"""What the Python call costs over the engine it wraps (issue 13's target: at most 5 % at 1M
points). For each size, the call's wall time against the engine's own (report.times["engine"],
measured in C++ around the engine call); the difference is the conversion in and out.

    PYTHONPATH=build/python/stage /usr/bin/python3 bench/python_overhead.py [sizes...]
"""

import sys
import time

import numpy as np

import pcl_ipd


def sphere(n, seed=1):
    p = np.random.default_rng(seed).normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1)[:, None]


def main(sizes):
    print("| points | dtype | call s | engine s | overhead s | overhead % |")
    print("|---:|---|---:|---:|---:|---:|")
    for n in sizes:
        for dtype in (np.float64, np.float32):
            p = sphere(n).astype(dtype)
            t0 = time.perf_counter()
            faces, report = pcl_ipd.reconstruct(p)
            call = time.perf_counter() - t0
            engine = report.times["engine"]
            print(f"| {n:,} | {np.dtype(dtype).name} | {call:.3f} | {engine:.3f} | "
                  f"{call - engine:.4f} | {100 * (call - engine) / engine:.2f} |", flush=True)


if __name__ == "__main__":
    main([int(float(s)) for s in sys.argv[1:]] or [100_000, 1_000_000])
