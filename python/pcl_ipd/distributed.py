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
import pickle
import resource
import time
import uuid

from . import Report, _pcl_ipd

__all__ = ["DEFAULT_SLAB_POINTS", "input_files", "plan", "reconstruct_file"]

# About 1 GB a slab task at the engine's ~700 bytes a point (docs/scaling.md).
DEFAULT_SLAB_POINTS = 1_000_000

_SUFFIXES = (".ply", ".pcd")


def input_files(inputs, exclude=None):
    """The files a cloud is read from, as absolute paths (the workers may run elsewhere): a
    file, a directory (its .ply and .pcd files by name, but for `exclude`, the output) or a
    list of files. Raises FileNotFoundError for what does not exist."""
    if isinstance(inputs, (str, os.PathLike)):
        path = os.fspath(inputs)
        if os.path.isdir(path):
            skip = os.path.abspath(exclude) if exclude is not None else None
            files = sorted(os.path.join(path, f) for f in os.listdir(path)
                           if f.lower().endswith(_SUFFIXES)
                           and os.path.abspath(os.path.join(path, f)) != skip)
            if not files:
                raise FileNotFoundError(f"'{path}' holds no .ply or .pcd files")
            return [os.path.abspath(f) for f in files]
        inputs = [path]
    files = [os.path.abspath(os.fspath(f)) for f in inputs]
    for f in files:
        if not os.path.isfile(f):
            raise FileNotFoundError(f"'{f}' does not exist or is not a file")
    if not files:
        raise ValueError("no input files")
    return files


def plan(inputs, slab_points=DEFAULT_SLAB_POINTS, exclude=None):
    """The slabs the input is cut into (reads it twice, and the bands about the cuts once)."""
    if not isinstance(slab_points, int) or isinstance(slab_points, bool) or slab_points < 1000:
        raise ValueError("slab_points must be an integer of at least 1000")
    return _pcl_ipd.plan_slabs(input_files(inputs, exclude), slab_points)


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
    r["rim_bytes"] = _rim_bytes(left) + _rim_bytes(right)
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
    taking a dict (stage "slabs" or "seams", done, total, triangles) as the faces of each task
    are written; a false answer (not None) cancels: then no output is written and
    report.cancelled is set.

    Returns a Report: ok, cancelled, message, points, usable, slabs, triangles, seconds,
    plan_seconds, warnings, tasks (per task: kind, index, loaded, seconds, peak_bytes, pid),
    rim_bytes (the rims the seam tasks take in) and gathered_bytes (the faces brought to this
    process). Raises FileNotFoundError or OSError when the input cannot be read or the output
    written, ValueError for a bad input or option, TypeError for an unknown one, MemoryError
    when a task runs out of memory, and what Dask raises when the cluster fails (KilledWorker
    after a task's workers died three times); the output file then does not appear either.
    """
    start = time.monotonic()
    options = _options(k, theta_deg, options)
    output = os.path.abspath(os.fspath(output))
    if not os.access(os.path.dirname(output), os.W_OK):
        raise PermissionError(f"cannot write '{output}': its directory is not writable")
    the_plan = plan(inputs, slab_points, exclude=output)
    plan_seconds = time.monotonic() - start
    stream = _pcl_ipd.FaceStream(output, the_plan.points)
    n = the_plan.slabs
    tasks, warnings = [], list(the_plan.warnings)
    sizes = {"rim_bytes": 0, "gathered_bytes": 0}

    def tell(stage, done, total):
        if progress is None:
            return True
        go = progress(dict(stage=stage, done=done, total=total, triangles=stream.count))
        return go is None or bool(go)

    def take(kind, index, result, faces):
        sizes["gathered_bytes"] += int(faces.nbytes)
        sizes["rim_bytes"] += int(result.get("rim_bytes", 0))
        stream.add(faces)
        stats = dict(kind=kind, index=index)
        stats.update(_stats(result))
        warnings.extend(stats.pop("warnings", []))
        tasks.append(stats)

    done = False
    try:
        if client is None:
            cancelled = _run_here(the_plan, options, take, tell, sizes)
        else:
            cancelled = _run_on(client, the_plan, options, take, tell, sizes)
        report = Report(ok=not cancelled, cancelled=cancelled,
                        message="cancelled" if cancelled else "", points=the_plan.points,
                        usable=the_plan.usable, slabs=n, triangles=stream.count,
                        plan_seconds=plan_seconds, tasks=tasks, warnings=warnings, **sizes)
        if not cancelled:
            stream.finish(the_plan.paths, "pcl_ipd.distributed, %d slabs" % n)
        done = True
    finally:
        if not done or cancelled:
            stream.abort()  # now, not when the frame holding it is collected
    report["seconds"] = time.monotonic() - start
    return report


def _run_here(the_plan, options, take, tell, sizes):
    """The tasks one after another, in the order their faces are written; True when
    cancelled."""
    n = the_plan.slabs
    after = None
    for s in range(n):
        slab = _mesh_slab(the_plan, s, options)
        if after is not None:
            seam = _stitch_seam(the_plan, s - 1, after, slab["before"], options)
            take("seam", s - 1, seam, seam["triangles"])
            if not tell("seams", s, n - 1):
                return True
        # Slab s's own faces follow seam s - 1's, as they do on a cluster.
        take("slab", s, slab, slab["written"])
        if not tell("slabs", s + 1, n):
            return True
        after = slab["after"]
    return False


def _plan_from(data):
    return pickle.loads(data)


def _run_on(client, the_plan, options, take, tell, sizes):
    """Submits the tasks, a window of slabs ahead of the faces written (so that finished
    slabs' faces do not pile up on the workers), and writes the faces in order; True when
    cancelled."""
    n = the_plan.slabs
    run = uuid.uuid4().hex[:12]
    # A task, not scattered data: if every worker holding the plan dies, Dask makes it again.
    plan_future = client.submit(_plan_from, pickle.dumps(the_plan), key=f"pcl_ipd-plan-{run}",
                                pure=False)
    window = max(4, 2 * sum(client.nthreads().values()))
    written, stats, afters, befores, seams = {}, {}, {}, {}, {}

    def submit_slab(s):
        f = client.submit(_mesh_slab, plan_future, s, options, key=f"pcl_ipd-slab-{run}-{s}",
                          pure=False)
        part = lambda name: client.submit(operator.itemgetter(name), f,
                                          key=f"pcl_ipd-{name}-{run}-{s}")
        written[s], stats[s] = part("written"), client.submit(
            _stats, f, key=f"pcl_ipd-slabstats-{run}-{s}")
        if s + 1 < n:
            afters[s] = part("after")
        if s > 0:
            befores[s] = part("before")
            seams[s - 1] = client.submit(_stitch_seam, plan_future, s - 1, afters.pop(s - 1),
                                         befores.pop(s), options,
                                         key=f"pcl_ipd-seam-{run}-{s - 1}", pure=False)
        # The slab's whole result is needed only by the tasks just submitted: the scheduler
        # keeps it until those are done, and frees it then.

    submitted = 0
    try:
        for s in range(n):
            while submitted < min(n, s + window):
                submit_slab(submitted)
                submitted += 1
            if s > 0:
                seam = seams.pop(s - 1).result()
                take("seam", s - 1, seam, seam.pop("triangles"))
                if not tell("seams", s, n - 1):
                    return True
            faces = written.pop(s).result()
            take("slab", s, stats.pop(s).result(), faces)
            if not tell("slabs", s + 1, n):
                return True
        return False
    finally:
        client.cancel([f for d in (written, stats, afters, befores, seams) for f in d.values()]
                      + [plan_future])
