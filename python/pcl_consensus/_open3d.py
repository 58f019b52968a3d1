# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""Open3D interop, without importing Open3D unless it is used: an
open3d.geometry.PointCloud in, an open3d.geometry.TriangleMesh out."""

from typing import Any, Optional, Tuple

import numpy as np


def _is_open3d_cloud(obj: Any) -> bool:
    cls = type(obj)
    return cls.__module__.startswith("open3d") and cls.__name__ == "PointCloud"


def cloud_arrays(cloud: Any) -> Tuple[np.ndarray, Optional[np.ndarray], str]:
    """(points, normals or None, name) of an open3d.geometry.PointCloud: float64 views of
    its buffers (no copy). TypeError for anything else."""
    if not _is_open3d_cloud(cloud):
        raise TypeError(
            "points must be a NumPy array of shape (N, 3) or (H, W, 3), or an "
            "open3d.geometry.PointCloud, got " + str(type(cloud))
        )
    points = np.asarray(cloud.points)
    normals = np.asarray(cloud.normals) if cloud.has_normals() else None
    return points, normals, "open3d.geometry.PointCloud"


def to_open3d(self: Any, compact: bool = False) -> Any:
    """This mesh as an open3d.geometry.TriangleMesh (imports Open3D).

    Vertices are the positions as meshed (the input points, or their denoised
    positions), one per input point so that triangles are the faces' indices;
    with compact=True only the points some face uses are kept (triangles renumbered),
    which an organized frame with many invalid pixels wants. Vertex normals are set.
    """
    import open3d as o3d  # imported here only: the module works without it

    positions = getattr(self, "vertices", None)
    if positions is None:  # a class Mesh: the points it was given
        positions = self.points
    normals = self.normals
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    normals = None if normals is None else np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(self.faces)
    if compact:
        used = np.unique(faces)
        renumber = np.full(len(positions), -1, dtype=np.int64)
        renumber[used] = np.arange(len(used))
        positions = positions[used]
        normals = None if normals is None else normals[used]
        faces = renumber[faces]
    mesh = o3d.geometry.TriangleMesh()
    mesh.vertices = o3d.utility.Vector3dVector(np.ascontiguousarray(positions))
    mesh.triangles = o3d.utility.Vector3iVector(np.ascontiguousarray(faces, dtype=np.int32))
    if normals is not None:
        mesh.vertex_normals = o3d.utility.Vector3dVector(np.ascontiguousarray(normals))
    return mesh
