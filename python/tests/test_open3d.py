# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""Open3D interop: a PointCloud in, a TriangleMesh out; Open3D imported only when used.
Skips (visibly in ctest) without python3-open3d."""

import subprocess
import sys

import numpy as np
import pytest

import pcl_consensus as pc
from conftest import fibonacci_sphere


def test_import_does_not_import_open3d():
    code = ("import sys, numpy as np, pcl_consensus as pc; "
            "r = pc.mesh(np.random.default_rng(1).normal(size=(300, 3)) * [1, 1, 0.01]); "
            "assert 'open3d' not in sys.modules, 'open3d imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_point_cloud_in_triangle_mesh_out():
    o3d = pytest.importorskip("open3d")
    points, normals = fibonacci_sphere(3000)
    cloud = o3d.geometry.PointCloud()
    cloud.points = o3d.utility.Vector3dVector(points)
    cloud.normals = o3d.utility.Vector3dVector(normals)
    result = pc.mesh(cloud)
    assert result.report["run"]["input"] == "open3d.geometry.PointCloud"
    assert result.report["run"]["normals"] == "kept"
    assert np.array_equal(result.faces, pc.mesh(points, normals).faces)
    mesh = result.to_open3d()
    assert isinstance(mesh, o3d.geometry.TriangleMesh)
    assert np.array_equal(np.asarray(mesh.triangles), result.faces)
    assert np.allclose(np.asarray(mesh.vertices), points, atol=1e-6)
    assert mesh.has_vertex_normals()
    assert mesh.is_edge_manifold() and mesh.is_vertex_manifold()
    assert mesh.is_watertight() and mesh.is_orientable()
    # Round trip: the mesh's vertices as a cloud again give the same faces.
    again = o3d.geometry.PointCloud()
    again.points = mesh.vertices
    again.normals = mesh.vertex_normals
    assert np.array_equal(pc.mesh(again).faces, result.faces)


def test_cloud_without_normals_and_compact_meshes():
    o3d = pytest.importorskip("open3d")
    points, _ = fibonacci_sphere(2000)
    holey = points.copy()
    holey[::10] = np.nan
    cloud = o3d.geometry.PointCloud()
    cloud.points = o3d.utility.Vector3dVector(holey)
    result = pc.mesh(cloud)
    assert result.report["run"]["normals"].startswith("estimated")
    full = result.to_open3d()
    assert len(full.vertices) == len(points)
    compact = result.to_open3d(compact=True)
    assert len(compact.vertices) == len(result.vertices_used)
    assert np.all(np.isfinite(np.asarray(compact.vertices)))
    assert len(compact.triangles) == len(result.faces)
    assert compact.is_edge_manifold()


def test_class_mesh_to_open3d():
    pytest.importorskip("open3d")
    points, normals = fibonacci_sphere(2000)
    mesh = pc.ConsensusReconstruction().reconstruct(points, normals).to_open3d()
    assert len(mesh.triangles) > 0 and mesh.is_edge_manifold()


def test_other_objects_are_type_errors():
    with pytest.raises(TypeError, match="open3d.geometry.PointCloud"):
        pc.mesh(object())
