# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""The one call on the shared bunny equals pcl_consensus_mesh byte for byte (the same
faces and the same report), for any thread count. Marker "data": ctest runs these as
python_tests_data (labels python, data); they fail, not skip, when the data folder
exists."""

import json
import subprocess

import numpy as np
import pytest

import pcl_consensus as pc

pytestmark = pytest.mark.data

TIMING_KEYS = {"stage_seconds", "total_seconds", "peak_memory_bytes"}


@pytest.fixture(scope="module")
def app_run(bunny_path, mesh_app, tmp_path_factory):
    work = tmp_path_factory.mktemp("app")
    out, report = work / "bunny.ply", work / "bunny.json"
    subprocess.run([mesh_app, str(bunny_path), str(out), "--report", str(report), "--quiet"],
                   check=True)
    vertices, faces = pc.read_mesh(str(out))
    return vertices, faces, json.loads(report.read_text())


def test_mesh_equals_the_app(bunny_path, app_run):
    vertices, app_faces, app_report = app_run
    points, normals, info = pc.read_cloud(str(bunny_path))
    assert info["has_normals"] and len(points) == 34834
    result = pc.mesh(points, normals)
    assert np.array_equal(vertices, points)  # the app writes every input point
    assert result.faces.shape == app_faces.shape
    assert np.array_equal(result.faces, app_faces)
    mine = {k: v for k, v in result.report.items() if k not in TIMING_KEYS}
    theirs = {k: v for k, v in app_report.items() if k not in TIMING_KEYS}
    mine["run"].pop("input"), theirs["run"].pop("input")
    mine["run"].pop("output"), theirs["run"].pop("output")
    assert mine == theirs


def test_threads_and_float64_give_the_apps_mesh(bunny_path, app_run):
    _, app_faces, _ = app_run
    points, normals, _ = pc.read_cloud(str(bunny_path))
    one = pc.mesh(points.astype(np.float64), normals.astype(np.float64), threads=1,
                  report="none")
    assert np.array_equal(one.faces, app_faces)


def test_open3d_reads_the_bunny_to_the_same_mesh(bunny_path, app_run):
    o3d = pytest.importorskip("open3d")
    _, app_faces, _ = app_run
    cloud = o3d.io.read_point_cloud(str(bunny_path))
    assert cloud.has_normals() and len(cloud.points) == 34834
    assert np.array_equal(pc.mesh(cloud, report="none").faces, app_faces)
