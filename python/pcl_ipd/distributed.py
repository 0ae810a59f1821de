"""Meshing a cloud file larger than one machine, as tasks on a Dask cluster.

    import pcl_ipd.distributed as pd
    from dask.distributed import Client
    report = pd.reconstruct_file("city.ply", "city_mesh.ply", client=Client("tcp://host:8786"))

The cloud (a binary PLY or PCD file, or a directory of them read as one cloud, in name order)
is cut across its longest axis into slabs of about `slab_points` points. Each slab is one task:
it reads its points (and a few spacings beyond) from the file by byte ranges and meshes them.
Each seam between two slabs is one more task: it reads the band about the cut and resumes
growth from the two rims its slabs left it (docs/algorithm.md §12). No task holds more than a
slab, whatever the cloud's size, and what each task makes depends on the plan alone: the mesh
is the same on any number of workers, in any order, and after a worker dies and its task is run
again. Workers must see the input files at the same paths (a shared file system).

The output is a binary PLY: every point of the input as a vertex, in file order, and the faces,
streamed to a scratch file as the tasks finish, in slab order, and renamed into place only once
complete. With client=None the same tasks run one after another in this process.
"""

import operator
import os
import resource
import time
import uuid

from . import Report, _pcl_ipd

__all__ = ["DEFAULT_SLAB_POINTS", "input_files", "plan", "reconstruct_file"]

# About 1 GB a slab task at the engine's ~700 bytes a point (docs/scaling.md).
DEFAULT_SLAB_POINTS = 1_000_000

_SUFFIXES = (".ply", ".pcd")


def input_files(inputs):
    """The files a cloud is read from: a file, a directory (its .ply and .pcd files, by name)
    or a list of files. Raises FileNotFoundError for what does not exist."""
    if isinstance(inputs, (str, os.PathLike)):
        path = os.fspath(inputs)
        if os.path.isdir(path):
            files = sorted(os.path.join(path, f) for f in os.listdir(path)
                           if f.lower().endswith(_SUFFIXES))
            if not files:
                raise FileNotFoundError(f"'{path}' holds no .ply or .pcd files")
            return files
        inputs = [path]
    files = [os.fspath(f) for f in inputs]
    for f in files:
        if not os.path.isfile(f):
            raise FileNotFoundError(f"'{f}' does not exist or is not a file")
    if not files:
        raise ValueError("no input files")
    return files


def plan(inputs, slab_points=DEFAULT_SLAB_POINTS):
    """The slabs the input is cut into (reads it twice, and the bands about the cuts once)."""
    if not isinstance(slab_points, int) or isinstance(slab_points, bool) or slab_points < 1000:
        raise ValueError("slab_points must be an integer of at least 1000")
    return _pcl_ipd.plan_slabs(input_files(inputs), slab_points)


def _peak_bytes():
    # ru_maxrss is in KiB on Linux: the worker process's peak so far.
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _mesh_slab(the_plan, s, options):
    r = _pcl_ipd.mesh_slab(the_plan, s, options)
    r["peak_bytes"] = _peak_bytes()
    r["pid"] = os.getpid()
    return r


def _stitch_seam(the_plan, j, left, right, options):
    r = _pcl_ipd.stitch_seam(the_plan, j, left, right, options)
    r["peak_bytes"] = _peak_bytes()
    r["pid"] = os.getpid()
    return r


def _stats(result):
    return {k: v for k, v in result.items()
            if k not in ("written", "before", "after", "triangles")}


def _rim_bytes(rim):
    return int(rim[0].nbytes + rim[1].nbytes)


def _options(k, theta_deg, extra):
    options = dict(extra)
    options["k"] = k
    options["theta_deg"] = theta_deg
    _pcl_ipd.check_options(options)  # a bad option fails here, not on every worker
    return options


def reconstruct_file(inputs, output, client=None, *, slab_points=DEFAULT_SLAB_POINTS, k=None,
                     theta_deg=None, progress=None, **options):
    """Meshes the cloud in `inputs` (see input_files) into the binary PLY `output`.

    client: a dask.distributed.Client (a LocalCluster's, or a scheduler's), or None to run the
    tasks here, one after another. slab_points: points a slab task meshes. k, theta_deg and
    the other options are reconstruct()'s (block_points, up, ...). progress: optional callable
    taking a dict (stage "slabs" or "seams" as tasks finish, done, total); return False to
    cancel: then no output is written and report.cancelled is set.

    Returns a Report: points, usable, slabs, triangles, seconds, plan_seconds, warnings,
    cancelled, tasks (per task: kind, index, loaded, seconds, peak_bytes, pid), rim_bytes (the
    rims the seam tasks take in) and gathered_bytes (the faces brought to this process).
    Raises FileNotFoundError or OSError when the input cannot be read, ValueError for a bad
    option or input (and no output is written then either).
    """
    start = time.monotonic()
    options = _options(k, theta_deg, options)
    the_plan = plan(inputs, slab_points)
    plan_seconds = time.monotonic() - start
    stream = _pcl_ipd.FaceStream(os.fspath(output))
    n = the_plan.slabs
    tasks, warnings = [], list(the_plan.warnings)
    sizes = {"rim_bytes": 0, "gathered_bytes": 0}
    cancelled = False

    def tell(stage, done, total):
        nonlocal cancelled
        if progress is not None and progress(dict(stage=stage, done=done, total=total)) is False:
            cancelled = True
        return not cancelled

    def take(kind, index, result, faces):
        sizes["gathered_bytes"] += int(faces.nbytes)
        stream.add(faces)
        stats = dict(kind=kind, index=index)
        stats.update(_stats(result) if isinstance(result, dict) else result)
        warnings.extend(stats.pop("warnings", []))
        tasks.append(stats)

    if client is None:
        prev = None
        for s in range(n):
            slab = _mesh_slab(the_plan, s, options)
            if prev is not None:
                sizes["rim_bytes"] += _rim_bytes(prev["after"]) + _rim_bytes(slab["before"])
                seam = _stitch_seam(the_plan, s - 1, prev["after"], slab["before"], options)
                if not tell("seams", s, n - 1):
                    break
                take("seam", s - 1, seam, seam["triangles"])
            if not tell("slabs", s + 1, n):
                break
            # Slab s's own faces follow seam s - 1's, as they do on a cluster.
            take("slab", s, slab, slab["written"])
            prev = {"after": slab["after"]}
    else:
        cancelled = _run_on(client, the_plan, options, take, tell, sizes)

    report = Report(points=the_plan.points, usable=the_plan.usable, slabs=n,
                    triangles=stream.count, plan_seconds=plan_seconds, tasks=tasks,
                    warnings=warnings, cancelled=cancelled, **sizes)
    if not cancelled:
        stream.finish(the_plan.paths, "pcl_ipd.distributed, %d slabs" % n)
    report["seconds"] = time.monotonic() - start
    return report


def _run_on(client, the_plan, options, take, tell, sizes):
    """Submits every task and writes their faces in order; True when cancelled."""
    n = the_plan.slabs
    run = uuid.uuid4().hex[:12]
    plan_future = client.scatter(the_plan, broadcast=True)
    slabs = [client.submit(_mesh_slab, plan_future, s, options, key=f"pcl_ipd-slab-{run}-{s}",
                           pure=False) for s in range(n)]
    part = lambda f, name, s: client.submit(operator.itemgetter(name), f,
                                            key=f"pcl_ipd-{name}-{run}-{s}")
    written = [part(f, "written", s) for s, f in enumerate(slabs)]
    stats = [client.submit(_stats, f, key=f"pcl_ipd-slabstats-{run}-{s}")
             for s, f in enumerate(slabs)]
    afters = [part(f, "after", s) for s, f in enumerate(slabs[:-1])]
    befores = [part(f, "before", s) for s, f in enumerate(slabs) if s > 0]
    seams = [client.submit(_stitch_seam, plan_future, j, afters[j], befores[j], options,
                           key=f"pcl_ipd-seam-{run}-{j}", pure=False) for j in range(n - 1)]
    rim_sizes = [client.submit(_rim_bytes, f, key=f"pcl_ipd-rimbytes-{run}-{i}")
                 for i, f in enumerate(afters + befores)]
    # The slabs' whole results are needed only by the tasks just submitted: the scheduler keeps
    # them until those are done, and frees them then.
    del slabs, afters, befores
    try:
        for s in range(n):
            if s > 0:
                seam = seams[s - 1].result()
                seams[s - 1] = None
                if not tell("seams", s, n - 1):
                    return True
                take("seam", s - 1, seam, seam.pop("triangles"))
            faces = written[s].result()
            written[s] = None
            if not tell("slabs", s + 1, n):
                return True
            take("slab", s, stats[s].result(), faces)
        sizes["rim_bytes"] += sum(client.gather(rim_sizes))
        return False
    finally:
        client.cancel([f for f in written + seams + stats + rim_sizes if f is not None])
