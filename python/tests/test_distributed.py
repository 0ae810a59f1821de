"""pcl_ipd.distributed: the same faces in this process and on 1 or 2 Dask workers, after a
worker is killed mid-run, and from a directory of tiles; a clean mesh; clear errors and no
output that looks complete when the input cannot be read or the run is cancelled."""

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

dd = pytest.importorskip("dask.distributed")
# Debian's tornado warns about its own event loop use inside distributed.
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
import pcl_ipd.distributed as pdist  # noqa: E402


def write_ply(path, points):
    points = np.ascontiguousarray(points, dtype="<f4")
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
                 "property float x\nproperty float y\nproperty float z\nend_header\n"
                 % len(points)).encode())
        f.write(points.tobytes())


def read_faces(path):
    with open(path, "rb") as f:
        data = f.read()
    head, body = data.split(b"end_header\n", 1)
    lines = head.decode().splitlines()
    nv = int(next(x for x in lines if x.startswith("element vertex")).split()[2])
    nf = int(next(x for x in lines if x.startswith("element face")).split()[2])
    rec = np.frombuffer(body[12 * nv:], dtype=np.dtype([("n", "u1"), ("v", "<i4", 3)]))
    assert len(rec) == nf and (rec["n"] == 3).all()
    return nv, rec["v"]


def sphere(n, seed):
    p = np.random.default_rng(seed).normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def assert_clean(faces, nv):
    """Every edge in at most two faces, once each way (a consistently oriented, edge-manifold
    mesh), no degenerate or repeated face; and nearly closed (a sphere's sample: at most a few
    small holes, where a seam's band meets its slab's mesh). Returns the open edges."""
    assert len(faces) > 0
    assert faces.min() >= 0 and faces.max() < nv
    f = faces.astype(np.int64)
    assert ((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])).all()
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    keys = directed[:, 0] * nv + directed[:, 1]
    assert len(np.unique(keys)) == len(keys), "a directed edge twice: not oriented alike"
    reverse = directed[:, 1] * nv + directed[:, 0]
    assert len(np.unique(np.sort(f, axis=1), axis=0)) == len(f)
    open_edges = int((~np.isin(reverse, keys)).sum())
    assert open_edges <= 4 * len(f) // 10000
    return open_edges


@pytest.fixture(scope="module")
def cloud(tmp_path_factory):
    d = tmp_path_factory.mktemp("dist")
    path = str(d / "sphere.ply")
    write_ply(path, sphere(120_000, 1))
    reference = str(d / "reference.ply")
    report = pdist.reconstruct_file(path, reference, slab_points=15_000)
    return d, path, reference, report


def cluster(workers):
    return dd.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, env={"OMP_NUM_THREADS": "1"})


def same_file(a, b):
    with open(a, "rb") as f, open(b, "rb") as g:
        return f.read() == g.read()


def test_in_process_mesh_is_clean_and_closed(cloud):
    d, path, reference, report = cloud
    assert report.slabs >= 6 and not report.cancelled
    nv, faces = read_faces(reference)
    assert nv == 120_000 and report.triangles == len(faces)
    assert_clean(faces, nv)
    kinds = [t["kind"] for t in report.tasks]
    assert kinds.count("slab") == report.slabs and kinds.count("seam") == report.slabs - 1
    assert max(t["loaded"] for t in report.tasks) < 2 * 15_000


@pytest.mark.parametrize("workers", [1, 2])
def test_same_faces_on_any_number_of_workers(cloud, workers):
    d, path, reference, _ = cloud
    out = str(d / f"workers{workers}.ply")
    with cluster(workers) as c, dd.Client(c) as client:
        report = pdist.reconstruct_file(path, out, client, slab_points=15_000)
        pids = set(client.run(os.getpid).values())
    assert same_file(out, reference)
    assert {t["pid"] for t in report.tasks} <= pids  # the tasks ran on the workers
    assert report.rim_bytes > 0 and report.gathered_bytes >= 12 * report.triangles


def test_a_killed_worker_changes_nothing(cloud):
    d, path, reference, _ = cloud
    out = str(d / "killed.ply")
    killed = []
    with cluster(2) as c, dd.Client(c) as client:
        pids = client.run(os.getpid)

        def kill_when_busy():
            # Kill a worker while it runs a slab task.
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and not killed:
                for addr, keys in client.processing().items():
                    if any("pcl_ipd-slab-" in str(k) for k in keys) and addr in pids:
                        os.kill(pids[addr], signal.SIGKILL)
                        killed.append(addr)
                        break
                time.sleep(0.01)

        t = threading.Thread(target=kill_when_busy)
        t.start()
        pdist.reconstruct_file(path, out, client, slab_points=15_000)
        t.join()
    assert killed, "no slab task was seen running"
    assert same_file(out, reference)


def test_directory_of_tiles_is_one_cloud(cloud, tmp_path):
    d, path, reference, _ = cloud
    points = sphere(120_000, 1)
    tiles = tmp_path / "tiles"
    tiles.mkdir()
    for i, part in enumerate(np.array_split(points, 3)):
        write_ply(str(tiles / f"tile{i}.ply"), part)
    out = str(tmp_path / "tiles.ply")
    pdist.reconstruct_file(str(tiles), out, slab_points=15_000)
    nv, faces = read_faces(out)
    _, ref = read_faces(reference)
    assert nv == 120_000 and np.array_equal(faces, ref)


def test_bad_input_is_an_error_and_writes_nothing(tmp_path):
    out = str(tmp_path / "out.ply")
    with pytest.raises(FileNotFoundError):
        pdist.reconstruct_file(str(tmp_path / "missing.ply"), out)
    ascii_ply = tmp_path / "ascii.ply"
    ascii_ply.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                         "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n")
    with pytest.raises(ValueError, match="binary"):
        pdist.reconstruct_file(str(ascii_ply), out)
    truncated = tmp_path / "truncated.ply"
    write_ply(str(truncated), sphere(5000, 2))
    truncated.write_bytes(truncated.read_bytes()[:-1000])
    with pytest.raises((ValueError, OSError)):
        pdist.reconstruct_file(str(truncated), out)
    with pytest.raises(TypeError, match="unknown option"):
        pdist.reconstruct_file(str(truncated), out, colour="red")
    with pytest.raises(ValueError, match="slab_points"):
        pdist.reconstruct_file(str(truncated), out, slab_points=10)
    assert os.listdir(tmp_path) == sorted(["ascii.ply", "truncated.ply"]) or \
        not any(f.startswith("out.ply") for f in os.listdir(tmp_path))


def test_cancel_writes_no_output(cloud, tmp_path):
    _, path, _, _ = cloud
    out = str(tmp_path / "cancelled.ply")
    report = pdist.reconstruct_file(path, out, slab_points=15_000,
                                    progress=lambda p: p["done"] < 2 and p["triangles"] >= 0)
    assert report.cancelled
    assert not any(f.startswith("cancelled.ply") for f in os.listdir(tmp_path))


def test_an_error_mid_run_leaves_nothing(cloud, tmp_path):
    _, path, _, _ = cloud
    out = str(tmp_path / "failed.ply")

    def fail(p):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        pdist.reconstruct_file(path, out, slab_points=15_000, progress=fail)
    assert os.listdir(tmp_path) == []


def test_relative_paths_and_output_in_the_input_directory(cloud, tmp_path, monkeypatch):
    _, path, reference, _ = cloud
    tiles = tmp_path / "tiles"
    tiles.mkdir()
    write_ply(str(tiles / "a.ply"), sphere(120_000, 1))
    monkeypatch.chdir(tmp_path)
    # The output lands among the tiles: a second run must not read it as one of them.
    for _ in range(2):
        pdist.reconstruct_file("tiles", "tiles/mesh.ply", slab_points=15_000)
        assert same_file("tiles/mesh.ply", reference)
    assert all(os.path.isabs(p) for p in pdist.plan("tiles", 15_000, "tiles/mesh.ply").paths)


def test_cli(cloud, tmp_path):
    _, path, reference, _ = cloud
    out = str(tmp_path / "cli.ply")
    run = lambda *a: subprocess.run([sys.executable, "-m", "pcl_ipd.dask_cli", *a],
                                    capture_output=True, text=True)
    r = run("--scheduler", "none", "--slab-points", "15000", "--quiet", path, out)
    assert r.returncode == 0, r.stderr
    assert "triangles" in r.stdout and same_file(out, reference)
    r = run("--scheduler", "none", "--quiet", str(tmp_path / "missing.ply"), out + "2")
    assert r.returncode == 1 and "missing.ply" in r.stderr
    assert not os.path.exists(out + "2")
