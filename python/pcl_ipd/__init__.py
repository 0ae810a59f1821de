"""pcl_ipd for Python: NumPy points in, triangle faces out.

    import numpy as np, pcl_ipd
    faces, report = pcl_ipd.reconstruct(points)          # points: (N, 3) float32/float64
    faces, report = pcl_ipd.reconstruct_image(depth_xyz) # an organized frame, (H, W, 3)

The faces are an (M, 3) int32 array of indices into the points, counter-clockwise about the
outward normal. The mesh is edge- and vertex-manifold, consistently oriented and free of
degenerate, duplicate and self-intersecting triangles (docs/algorithm.md). The run releases the
GIL; a progress callback can cancel it, and so can Ctrl-C: either way the partial mesh (still a
valid one) comes back with report.cancelled set. Bad input raises ValueError with the library's
message.
"""

from . import _pcl_ipd

__all__ = ["reconstruct", "reconstruct_image", "Report", "PointState"]


class Report(dict):
    """What a run produced besides the faces, as a dict with attribute access: ok, cancelled,
    interrupted (by Ctrl-C), message, warnings, method ("growth" or "grid"), projection,
    off_grid, components, blocks, duplicates, holes_filled, mean_spacing, times (seconds per
    stage; "engine" is the whole engine call), states (uint8 per point, see PointState),
    part_ids (int32 per point, -1 when unused) and boundary_loops (int32 arrays, each along the
    front direction)."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


class PointState:
    """The values of Report.states."""

    NONE = _pcl_ipd.point_states["NONE"]  # not usable: non-finite or a duplicate
    FREE = _pcl_ipd.point_states["FREE"]  # usable, in no triangle
    FRONT = _pcl_ipd.point_states["FRONT"]  # on an active edge (a cancelled run only)
    BOUNDARY = _pcl_ipd.point_states["BOUNDARY"]  # on a boundary loop
    FIXED = _pcl_ipd.point_states["FIXED"]  # inside the mesh: its fan is closed


def reconstruct(points, normals=None, k=None, theta_deg=None, *, energy=None,
                min_angle_deg=None, max_normal_deviation_deg=None, preferred_max_fold_deg=None,
                max_surface_deviation_deg=None, retry_passes=None, max_hole_edges=None,
                min_tunnel_edges=None, up=None, use_input_normals=None, block_points=None,
                viewpoint=None, outward_centre=None, progress=None, mesh=None, trusted=False,
                finished=None, viewpoints=None):
    """Triangulates unorganized points by improved IPD region growing.

    points: (N, 3) array (float32 or float64; rows with NaN or infinities are left out).
    normals: optional (N, 3), used only to orient seed triangles.
    Options left at None take the library's defaults (k=30, theta_deg=45, ...; see
    pcl_ipd::Parameters): k, theta_deg, energy ("literal" or "half"), min_angle_deg,
    max_normal_deviation_deg, preferred_max_fold_deg, max_surface_deviation_deg,
    retry_passes, max_hole_edges, min_tunnel_edges, up (3 numbers), use_input_normals,
    block_points (0: one block; blocks grow in parallel, the mesh is the same on any number
    of threads), viewpoint (3 numbers: the points are one scan from there; the mesh faces
    it, with no back face), outward_centre (3 numbers: seeds nothing else orients
    face away from it, not from the points' centroid).
    viewpoints: optional (N, 3), where the sensor that saw each point stood, for points merged
    from scans taken from several places: the mesh faces its points' sensors. A row with
    NaN has no sensor (viewpoint, if given, stands in for it).
    progress: optional callable taking a dict (stage, done, total, triangles); return False
    to cancel.
    mesh, trusted, finished: resume growth from these faces ((M, 3) indices into points,
    counter-clockwise about the outward normal), which stay as they are and come first in
    the result: to add a scan, append its points and pass the mesh of the others.
    trusted=True skips testing the given faces against each other (an earlier result of
    this library on these points). finished: vertices of the mesh that get no new triangle.

    Returns (faces, report): faces an (M, 3) int32 array, report a Report.
    """
    options = dict(k=k, theta_deg=theta_deg, energy=energy, min_angle_deg=min_angle_deg,
                   max_normal_deviation_deg=max_normal_deviation_deg,
                   preferred_max_fold_deg=preferred_max_fold_deg,
                   max_surface_deviation_deg=max_surface_deviation_deg,
                   retry_passes=retry_passes, max_hole_edges=max_hole_edges,
                   min_tunnel_edges=min_tunnel_edges, up=up,
                   use_input_normals=use_input_normals, block_points=block_points,
                   viewpoint=viewpoint, outward_centre=outward_centre)
    faces, report = _pcl_ipd.reconstruct(points, normals, options, progress, mesh,
                                         bool(trusted), finished, viewpoints)
    return faces, Report(report)


def reconstruct_image(points, viewpoint=(0.0, 0.0, 0.0), orientation=(1.0, 0.0, 0.0, 0.0), *,
                      min_view_angle_deg=None, max_depth_jump=None, max_edge_length=None,
                      min_angle_deg=None, max_hole_edges=None, progress=None):
    """Meshes an organized frame (an RGB-D or stereo image of points, a LiDAR range image) on
    its pixel grid, in milliseconds.

    points: (H, W, 3) array, NaN where a pixel has no return.
    viewpoint, orientation: the sensor's pose in the points' frame (orientation a unit
    quaternion w, x, y, z), as pcl::PointCloud's sensor_origin_ and sensor_orientation_.
    min_view_angle_deg (12.5), max_depth_jump (0.08 of the range): an edge that close to the
    sensor's ray and with a larger depth step is a depth discontinuity and is not made;
    max_edge_length: a, (a, b) or (a, b, c), no edge longer than a + b r + c r^2.
    Raises ValueError when the points are not an image seen from that pose.

    Returns (faces, report) as reconstruct(); faces index the flattened image (row * W + col)
    and face the sensor.
    """
    options = dict(min_view_angle_deg=min_view_angle_deg, max_depth_jump=max_depth_jump,
                   max_edge_length=max_edge_length, min_angle_deg=min_angle_deg,
                   max_hole_edges=max_hole_edges)
    faces, report = _pcl_ipd.reconstruct_image(points, viewpoint, orientation, options,
                                               progress)
    return faces, Report(report)
