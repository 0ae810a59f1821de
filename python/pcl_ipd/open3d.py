"""Open3D interop: an open3d.geometry.PointCloud in, an open3d.geometry.TriangleMesh out.

    import open3d as o3d, pcl_ipd.open3d
    mesh = pcl_ipd.open3d.reconstruct(o3d.io.read_point_cloud("scan.ply"))
"""

import numpy as np

from . import reconstruct as _reconstruct

__all__ = ["reconstruct"]


def reconstruct(pcd, return_report=False, **options):
    """Meshes the points of `pcd` with pcl_ipd.reconstruct (same options). The mesh's vertices
    are all of the cloud's points, in its order, with its colours and normals where it has
    them. Returns the TriangleMesh, or (mesh, report) with return_report=True."""
    import open3d as o3d  # not at import time: the package works without Open3D

    points = np.asarray(pcd.points)
    normals = np.asarray(pcd.normals) if pcd.has_normals() else None
    faces, report = _reconstruct(points, normals, **options)
    mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(points),
                                     o3d.utility.Vector3iVector(faces))
    if pcd.has_colors():
        mesh.vertex_colors = pcd.colors
    if pcd.has_normals():
        mesh.vertex_normals = pcd.normals
    return (mesh, report) if return_report else mesh
