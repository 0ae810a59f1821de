"""pcl_ipd_dask: meshes a cloud file on a Dask cluster (see pcl_ipd.distributed).

    pcl_ipd_dask --scheduler local:2 cloud.ply mesh.ply
    pcl_ipd_dask --scheduler tcp://host:8786 tiles/ mesh.ply
    pcl_ipd_dask --scheduler none cloud.ply mesh.ply      # the same tasks, in this process
"""

import argparse
import json
import os
import sys

from . import distributed


def _cluster(spec, memory_limit):
    """A Client for --scheduler: local:N starts a LocalCluster of N one-thread worker processes
    (the engine's own threads set to one, so that N workers use N cores); anything else is a
    scheduler's address."""
    from dask.distributed import Client, LocalCluster
    if spec.startswith("local:"):
        try:
            workers = int(spec[len("local:"):])
        except ValueError:
            workers = 0
        if workers < 1:
            raise SystemExit(f"pcl_ipd_dask: --scheduler {spec}: local:N needs N >= 1")
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, memory_limit=memory_limit,
                               env={"OMP_NUM_THREADS": "1"})
        return Client(cluster), cluster
    return Client(spec), None


def _bar(state):
    width = 30
    done = int(width * state["done"] / max(state["total"], 1))
    sys.stderr.write("\r%-5s [%s%s] %d/%d" % (state["stage"], "#" * done, "." * (width - done),
                                              state["done"], state["total"]))
    sys.stderr.flush()
    return True


def main(argv=None):
    ap = argparse.ArgumentParser(prog="pcl_ipd_dask", description=__doc__.splitlines()[0])
    ap.add_argument("--scheduler", required=True,
                    help="local:N (a LocalCluster of N workers), a scheduler address "
                         "(tcp://host:8786), or none (this process)")
    ap.add_argument("input", help="a binary .ply/.pcd file, or a directory of them")
    ap.add_argument("output", help="the mesh, a binary PLY")
    ap.add_argument("--slab-points", type=int, default=distributed.DEFAULT_SLAB_POINTS,
                    help="points a slab task meshes (default %(default)s)")
    ap.add_argument("--k", type=int, default=None, help="neighbours per point (default 30)")
    ap.add_argument("--theta", type=float, default=None, help="theta in degrees (default 45)")
    ap.add_argument("--memory-limit", default="auto",
                    help="per worker of a local cluster, as Dask reads it (default auto)")
    ap.add_argument("--report", help="write the report as JSON here")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)

    client = cluster = None
    try:
        if args.scheduler != "none":
            client, cluster = _cluster(args.scheduler, args.memory_limit)
        report = distributed.reconstruct_file(
            args.input, args.output, client, slab_points=args.slab_points, k=args.k,
            theta_deg=args.theta, progress=None if args.quiet else _bar)
    except (OSError, ValueError, MemoryError) as e:
        if not args.quiet:
            sys.stderr.write("\n")
        what = "out of memory: " if isinstance(e, MemoryError) else ""
        sys.stderr.write(f"pcl_ipd_dask: {what}{e}\n")
        return 1
    except Exception as e:  # a task's failure on the cluster (KilledWorker, ...): one line
        if type(e).__name__ not in ("KilledWorker", "CancelledError", "TimeoutError"):
            raise
        sys.stderr.write(f"\npcl_ipd_dask: the cluster failed: {type(e).__name__}: {e}\n")
        return 1
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    if not args.quiet:
        sys.stderr.write("\n")
    for w in report.warnings:
        sys.stderr.write(f"warning: {w}\n")
    peak = max((t["peak_bytes"] for t in report.tasks), default=0)
    print(f"{report.usable} points in {report.slabs} slabs: {report.triangles} triangles "
          f"in {report.seconds:.1f} s (plan {report.plan_seconds:.1f} s); "
          f"peak worker memory {peak / 2**20:.0f} MiB; wrote {args.output}")
    if args.report:
        with open(args.report, "w") as f:
            json.dump(dict(report), f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
