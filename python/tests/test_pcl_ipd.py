"""The Python package: NumPy in, faces out, with the library's guarantees, errors and controls."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import pcl_ipd


def sphere(n, seed=1, dtype=np.float64):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    return (p / np.linalg.norm(p, axis=1)[:, None]).astype(dtype)


def edges_of(faces):
    """Directed edges of the faces, one row each."""
    return np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])


def check_manifold(points, faces):
    assert faces.dtype == np.int32 and faces.ndim == 2 and faces.shape[1] == 3
    if len(faces) == 0:
        return 0
    assert faces.min() >= 0 and faces.max() < len(points)
    assert np.all(faces[:, 0] != faces[:, 1]) and np.all(faces[:, 1] != faces[:, 2])
    assert np.all(faces[:, 0] != faces[:, 2])
    directed = edges_of(faces)
    # Consistently oriented and edge-manifold: every directed edge once.
    assert len(np.unique(directed, axis=0)) == len(directed)
    undirected = np.sort(directed, axis=1)
    _, counts = np.unique(undirected, axis=0, return_counts=True)
    assert counts.max() <= 2
    return int(np.sum(counts == 1))  # boundary edges


def test_closed_sphere_and_report():
    p = sphere(20000)
    faces, report = pcl_ipd.reconstruct(p)
    assert report.ok and not report.cancelled and report.method == "growth"
    assert check_manifold(p, faces) == 0
    assert report.components == 1 and len(report.boundary_loops) == 0
    assert report.states.dtype == np.uint8 and len(report.states) == len(p)
    assert np.all(report.states == pcl_ipd.PointState.FIXED)
    assert report.part_ids.dtype == np.int32 and np.all(report.part_ids == 0)
    # Outward: the sphere's faces turn about its outward normals.
    a, b, c = p[faces[:, 0]], p[faces[:, 1]], p[faces[:, 2]]
    assert np.mean(np.einsum("ij,ij->i", np.cross(b - a, c - a), a + b + c) > 0) > 0.999
    assert report.times["engine"] > 0


def test_float32_and_strided_input_give_the_same_mesh():
    p = sphere(5000)
    faces, _ = pcl_ipd.reconstruct(p)
    f32, _ = pcl_ipd.reconstruct(p.astype(np.float32).astype(np.float64))
    f32_direct, _ = pcl_ipd.reconstruct(p.astype(np.float32))
    assert np.array_equal(f32, f32_direct)
    wide = np.zeros((len(p), 5))
    wide[:, 1:4] = p
    strided, _ = pcl_ipd.reconstruct(wide[:, 1:4])  # a view with a row stride of 5 doubles
    assert np.array_equal(strided, faces)
    again, _ = pcl_ipd.reconstruct(p)
    assert np.array_equal(again, faces)  # deterministic


def test_options_and_open_surfaces():
    rng = np.random.default_rng(3)
    xy = rng.uniform(-1, 1, size=(4000, 2))
    plane = np.column_stack([xy, 0.01 * np.sin(3 * xy[:, 0])])
    faces, report = pcl_ipd.reconstruct(plane, k=20, theta_deg=40, energy="half", up=(0, 0, 1))
    assert check_manifold(plane, faces) > 0
    assert len(report.boundary_loops) >= 1
    loop = report.boundary_loops[0]
    assert loop.dtype == np.int32 and np.all(report.states[loop] == pcl_ipd.PointState.BOUNDARY)
    # NaN rows are left out, not an error.
    holes = plane.copy()
    holes[::10] = np.nan
    faces, report = pcl_ipd.reconstruct(holes)
    assert not np.isin(faces, np.arange(0, len(holes), 10)).any()
    assert np.all(report.states[::10] == pcl_ipd.PointState.NONE)


def test_each_point_faces_its_own_sensor():
    # Two patches seen from opposite sides: one from above, one from below.
    rng = np.random.default_rng(5)
    xy = rng.uniform(0, 1, size=(3000, 2))
    a = np.column_stack([xy, 0.02 * np.sin(4 * xy[:, 0])])
    b = a + (3.0, 0.0, 0.0)
    points = np.vstack([a, b])
    sensors = np.vstack([np.tile((0.5, 0.5, 4.0), (3000, 1)), np.tile((3.5, 0.5, -4.0), (3000, 1))])

    def away(faces):
        p = points[faces]
        n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        return int(np.sum(np.einsum('ij,ij->i', n, sensors[faces[:, 0]] - p[:, 0]) <= 0))

    faces, _ = pcl_ipd.reconstruct(points, viewpoints=sensors)
    check_manifold(points, faces)
    assert away(faces) == 0
    # One viewpoint turns the far patch away from its sensor.
    faces, _ = pcl_ipd.reconstruct(points, viewpoint=(0.5, 0.5, 4.0))
    assert away(faces) > len(faces) // 3
    # NaN rows give no vote; the single viewpoint votes for them.
    partial = sensors.copy()
    partial[:3000] = np.nan
    faces, _ = pcl_ipd.reconstruct(points, viewpoints=partial, viewpoint=(0.5, 0.5, 4.0))
    assert away(faces) == 0
    # Without it they have no sensor, and are meshed all the same.
    faces, _ = pcl_ipd.reconstruct(points, viewpoints=partial)
    assert np.sum(faces[:, 0] < 3000) > 0.45 * len(faces)
    assert away(faces[faces[:, 0] >= 3000]) == 0


@pytest.mark.parametrize("call, message", [
    (lambda: pcl_ipd.reconstruct(sphere(100)[:2]), "fewer than three"),
    (lambda: pcl_ipd.reconstruct(np.full((50, 3), np.nan)), "fewer than three"),
    (lambda: pcl_ipd.reconstruct(sphere(100)[:, :2]), "shape"),
    (lambda: pcl_ipd.reconstruct(sphere(100), k=1), "k nearest"),
    (lambda: pcl_ipd.reconstruct(sphere(100), theta_deg=95), "theta"),
    (lambda: pcl_ipd.reconstruct(sphere(100), energy="best"), "energy"),
    (lambda: pcl_ipd.reconstruct(sphere(100), normals=np.zeros((3, 3))), "normals"),
    (lambda: pcl_ipd.reconstruct(sphere(100), viewpoints=np.zeros((3, 3))), "viewpoints"),
    (lambda: pcl_ipd.reconstruct(sphere(100), mesh=[[0, 1, 1000]]), "mesh face"),
    (lambda: pcl_ipd.reconstruct(np.array([["a", "b", "c"]] * 5)), "real numbers"),
    (lambda: pcl_ipd.reconstruct_image(np.zeros((4, 3))), "height, width, 3"),
    (lambda: pcl_ipd.reconstruct(sphere(100), mesh=[[0.5, 1, 2]]), "integer"),
    (lambda: pcl_ipd.reconstruct(sphere(100), finished=[1, 2]), "need the mesh"),
    (lambda: pcl_ipd.reconstruct(sphere(100), mesh=[[0, 1, 2]], finished=[2**40]), "finished"),
    (lambda: pcl_ipd.reconstruct(sphere(100), k=2**40), "out of range"),
    (lambda: pcl_ipd.reconstruct(sphere(100), viewpoint=(0, np.nan, 0)), "finite"),
    (lambda: pcl_ipd.reconstruct_image(depth_image(), viewpoint=(np.inf, 0, 0)), "finite"),
    (lambda: pcl_ipd.reconstruct_image(depth_image(), orientation=(0, 0, 0, 0)), "quaternion"),
])
def test_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_unknown_option_is_an_error():
    with pytest.raises(TypeError, match="unexpected keyword|unknown option"):
        pcl_ipd.reconstruct(sphere(100), kk=3)


@pytest.mark.parametrize("options", [
    dict(k=3.5), dict(theta_deg="45"), dict(up="abc"), dict(energy=3),
    dict(use_input_normals="no"), dict(block_points=True),
])
def test_an_option_of_the_wrong_type_is_a_type_error(options):
    with pytest.raises(TypeError):
        pcl_ipd.reconstruct(sphere(100), **options)


def test_progress_answers_are_read_as_truth_values():
    p = sphere(5000)
    for answer in ([], "", 0, np.bool_(False)):
        _, report = pcl_ipd.reconstruct(p, progress=lambda d, a=answer: a)
        assert report.cancelled, answer
    for answer in ([1], "yes", 1, np.bool_(True), None):
        _, report = pcl_ipd.reconstruct(p, progress=lambda d, a=answer: a)
        assert not report.cancelled, answer

    class Bad:
        def __bool__(self):
            raise ZeroDivisionError("no truth here")

    with pytest.raises(ZeroDivisionError, match="no truth here"):
        pcl_ipd.reconstruct(p, progress=lambda d: Bad())


def test_finished_points_get_no_new_triangle():
    p = sphere(8000, seed=6)
    cap = np.flatnonzero(p[:, 2] < 0.6)  # a sphere with a hole at the top
    part, report = pcl_ipd.reconstruct(p[cap])
    given = cap[part]
    rim = cap[np.concatenate(report.boundary_loops)]
    faces, _ = pcl_ipd.reconstruct(p, mesh=given, trusted=True, finished=rim)
    new = faces[len(given):]
    assert not np.isin(new, rim).any()
    check_manifold(p, faces)
    # Any integer dtype reads the same (a converted copy must outlive its view).
    again, _ = pcl_ipd.reconstruct(p, mesh=given.astype(np.uint32), trusted=True,
                                   finished=rim.astype(np.uint16))
    assert np.array_equal(again, faces)


def test_progress_cancels_with_a_valid_partial_mesh():
    p = sphere(30000)
    seen = []

    def progress(d):
        seen.append(d["stage"])
        return not (d["stage"] == "growth" and d["triangles"] > 5000)

    faces, report = pcl_ipd.reconstruct(p, progress=progress)
    assert report.cancelled and not report.interrupted
    assert 0 < len(faces) < 2 * len(p) - 4
    assert "growth" in seen
    check_manifold(p, faces)


def test_an_exception_in_progress_is_raised_after_the_run():
    def progress(d):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        pcl_ipd.reconstruct(sphere(3000), progress=progress)


def test_ctrl_c_returns_the_partial_mesh():
    # Ctrl-C at any time: here while the neighbours are searched, seen by the library itself.
    p = sphere(200000, seed=5)
    timer = threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        faces, report = pcl_ipd.reconstruct(p)
    finally:
        timer.cancel()
    assert report.cancelled and report.interrupted
    check_manifold(p, faces)
    # And during growth, where Python's handler raises in the progress callback.
    sent = []

    def progress(d):
        if d["stage"] == "growth" and d["triangles"] > 1000 and not sent:
            sent.append(1)
            os.kill(os.getpid(), signal.SIGINT)
        return True

    small = sphere(30000)
    faces, report = pcl_ipd.reconstruct(small, progress=progress)
    assert report.cancelled and report.interrupted and len(faces) > 1000
    assert "interrupted" in report.message
    check_manifold(small, faces)


def test_the_gil_is_released_during_the_run():
    p = sphere(100000, seed=7)
    result = {}
    worker = threading.Thread(target=lambda: result.update(out=pcl_ipd.reconstruct(p)))
    ticks = 0
    start = time.monotonic()
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.005)
    elapsed = time.monotonic() - start
    worker.join()
    assert result["out"][1].ok
    # This thread woke about every 5 ms all along: it was never kept waiting for the GIL.
    assert ticks >= 0.3 * elapsed / 0.005, (ticks, elapsed)


def test_resume_from_a_mesh_keeps_it_first():
    p = sphere(20000, seed=2)
    top = np.flatnonzero(p[:, 2] > 0)
    part, _ = pcl_ipd.reconstruct(p[top])
    given = top[part]  # indices into all points
    faces, report = pcl_ipd.reconstruct(p, mesh=given, trusted=True)
    assert np.array_equal(faces[:len(given)], given)
    assert check_manifold(p, faces) == 0 and report.components == 1


def depth_image(h=60, w=80):
    f = 0.5 * w / np.tan(np.radians(30))
    v, u = np.mgrid[0:h, 0:w]
    z = 2.0 + 0.3 * np.sin(u / 15.0) + 0.01 * v
    img = np.stack([(u - (w - 1) / 2) / f * z, (v - (h - 1) / 2) / f * z, z], axis=-1)
    img[20:24, 30:33] = np.nan  # no return there
    return img


def test_organized_image_on_its_grid():
    img = depth_image()
    faces, report = pcl_ipd.reconstruct_image(img)
    for limit in (10.0, (10.0, 0.0), (10.0, 0.0, 0.0)):  # a, (a, b) or (a, b, c)
        same, _ = pcl_ipd.reconstruct_image(img, max_edge_length=limit)
        assert np.array_equal(same, faces)
    with pytest.raises(ValueError, match="no triangle"):
        pcl_ipd.reconstruct_image(img, max_edge_length=1e-9)
    assert report.method == "grid" and report.projection == "pinhole" and report.off_grid == 0
    flat = img.reshape(-1, 3)
    check_manifold(flat, faces)
    assert np.all(np.isfinite(flat[faces]).all(axis=(1, 2)))
    # Facing the sensor at the origin.
    a, b, c = flat[faces[:, 0]], flat[faces[:, 1]], flat[faces[:, 2]]
    assert np.all(np.einsum("ij,ij->i", np.cross(b - a, c - a), -a) > 0)
    with pytest.raises(ValueError, match="not an image"):
        pcl_ipd.reconstruct_image(img, viewpoint=(5.0, 0.0, 0.0))


def test_open3d_interop():
    o3d = pytest.importorskip("open3d")
    import pcl_ipd.open3d

    p = sphere(5000, seed=4)
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(p))
    pcd.colors = o3d.utility.Vector3dVector(np.abs(p))
    mesh, report = pcl_ipd.open3d.reconstruct(pcd, return_report=True, k=25)
    faces, _ = pcl_ipd.reconstruct(p, k=25)
    assert np.array_equal(np.asarray(mesh.triangles), faces)
    assert len(mesh.vertices) == len(p) and mesh.has_vertex_colors()
    assert mesh.is_edge_manifold() and mesh.is_vertex_manifold() and mesh.is_watertight()
    assert report.ok
