# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""pcl_consensus.mesh(): arrays in and out, options, organized input, threads."""

import numpy as np
import pytest

import pcl_consensus as pc
from conftest import depth_frame, fibonacci_sphere


def check_closed_manifold(points, faces):
    report = pc.mesh_report(points, faces)
    assert report["nonmanifold_edges"] == 0
    assert report["nonmanifold_vertices"] == 0
    assert report["same_direction_halfedge_pairs"] == 0
    return report


def test_sphere_is_a_closed_manifold_mesh(sphere):
    points, normals = sphere
    result = pc.mesh(points, normals)
    assert result.faces.dtype == np.int32 and result.faces.shape[1] == 3
    assert result.faces.min() >= 0 and result.faces.max() < len(points)
    report = check_closed_manifold(points, result.faces)
    assert report["boundary_edges"] == 0 and report["components"] == 1
    assert report["euler"] == 2  # a sphere
    # Every face agrees with the outward normals.
    a, b, c = (points[result.faces[:, k]] for k in range(3))
    n = np.cross(b - a, c - a)
    assert np.all(np.einsum("ij,ij->i", n, a) > 0)
    # The result's own report and vertices_used.
    assert result.report["faces"] == len(result.faces)
    assert result.report["vertices_used"] == len(result.vertices_used)
    assert np.array_equal(result.vertices_used, np.unique(result.faces))
    assert result.scores.dtype == np.float32 and len(result.scores) == len(result.faces)
    assert result.report["run"]["normals"] == "kept"
    assert np.allclose(result.vertices, points, atol=1e-6)


def test_dtypes_and_memory_orders_give_the_same_faces(sphere):
    points, normals = sphere
    reference = pc.mesh(points, normals, report="none").faces
    f32 = points.astype(np.float32)
    variants = [
        (f32, normals.astype(np.float32)),
        (np.asfortranarray(points), np.asfortranarray(normals)),
        # A strided view (every column of a wider array): read through the strides.
        (np.hstack([points, points])[:, :3], normals),
        (points.tolist(), normals.tolist()),
    ]
    for p, n in variants:
        assert np.array_equal(pc.mesh(p, n, report="none").faces, reference)


def test_views_are_read_in_place_and_left_untouched(sphere):
    # The library reads the caller's buffer: a view into a bigger array works and the
    # array is left untouched.
    points, normals = sphere
    big = np.zeros((len(points), 6))
    big[:, :3] = points
    before = big.copy()
    pc.mesh(big[:, :3], normals, report="none")
    assert np.array_equal(big, before)


def test_estimated_normals_and_notes(sphere):
    points, _ = sphere
    result = pc.mesh(points)
    assert any("estimating" in note for note in result.notes)
    assert result.report["run"]["normals"].startswith("estimated")
    check_closed_manifold(points, result.faces)
    assert result.report["vertex_coverage"] > 0.99


def test_options_reach_the_pipeline(sphere):
    points, normals = sphere
    bpa = pc.mesh(points, normals, method="bpa", samples=2)
    assert bpa.report["run"]["method"] == "bpa" and len(bpa.scores) == 0
    sweep = pc.mesh(points, normals, sampler="bpa", samples=4, min_votes=1, pairs=True)
    assert sweep.report["run"]["sampler"] == "bpa"
    assert sweep.report["samples"] == 4
    tiled = pc.mesh(points, normals, method="tiled", tile_points=1000)
    assert tiled.report["run"]["cells"] >= 4
    assert tiled.origins is not None and len(tiled.origins) == len(tiled.faces)
    check_closed_manifold(points, tiled.faces)
    radii = pc.mesh(points, normals, method="bpa", radii=[0.05, 0.08])
    assert len(radii.faces) > 0


def test_threads_do_not_change_the_mesh(sphere):
    points, normals = sphere
    one = pc.mesh(points, normals, threads=1, report="none").faces
    two = pc.mesh(points, normals, threads=2, report="none").faces
    assert np.array_equal(one, two)
    t1 = pc.mesh(points, normals, method="tiled", tile_points=1000, threads=1).faces
    t2 = pc.mesh(points, normals, method="tiled", tile_points=1000, threads=2).faces
    assert np.array_equal(t1, t2)


def test_organized_frame_with_nan_pixels():
    frame = depth_frame()
    h, w, _ = frame.shape
    result = pc.mesh(frame)
    assert result.shape == (h, w)
    assert result.report["run"]["sampler"] == "grid"
    flat = frame.reshape(-1, 3)
    valid = np.all(np.isfinite(flat), axis=1)
    assert result.report["run"]["dropped_non_finite"] == int((~valid).sum())
    assert np.all(valid[result.faces])  # no face on an invalid pixel
    assert np.array_equal(result.kept_indices, np.flatnonzero(valid))
    # Faces index pixels: row * W + col, and they are the frame's own points.
    report = pc.mesh_report(np.nan_to_num(flat), result.faces)
    assert report["nonmanifold_edges"] == 0 and report["nonmanifold_vertices"] == 0
    assert report["vertices_used"] > 0.95 * valid.sum()
    # Estimated normals are oriented toward the sensor at the origin.
    n = result.normals[valid]
    assert np.all(np.einsum("ij,ij->i", n, flat[valid]) < 0)
    # The same frame as float32, Fortran order: the same mesh.
    again = pc.mesh(np.asfortranarray(frame.astype(np.float32)))
    assert np.array_equal(again.faces, result.faces)


def test_non_finite_points_are_dropped_and_indices_stay_the_inputs(sphere):
    points, normals = sphere
    holey = points.copy()
    holey[::50] = np.nan
    result = pc.mesh(holey, normals)
    dropped = np.zeros(len(points), bool)
    dropped[::50] = True
    assert not np.any(dropped[result.faces])
    assert result.report["run"]["dropped_non_finite"] == int(dropped.sum())
    assert np.all(np.isnan(result.vertices[dropped]))


def test_pipeline_object_and_options():
    options = pc.PipelineOptions(method="tiled")
    options.tile_points = 2000
    assert options.tile_points == 2000 and options.k is None
    assert options.to_dict() == {"method": "tiled", "tile_points": 2000}
    options.tile_points = None  # back to the library default
    assert options.tile_points is None
    assert "tile_points" in pc.PipelineOptions.names()
    assert "target points per cell" in pc.PipelineOptions.help("tile_points")
    assert "--tile-points" in pc.PipelineOptions.__doc__  # the table's --help text
    pipeline = pc.MeshingPipeline(options, report="summary", threads=1)
    assert pipeline.options.threads == 1 and pipeline.report_level == "summary"
    points, normals = fibonacci_sphere(3000)
    result = pipeline.run(points, normals)
    assert result.report["run"]["method"] == "tiled"
    assert result.report["faces_intersecting"] is None  # summary: not counted
    assert pipeline.estimate_peak_memory(10**6) > 0


def test_progress_callback_sees_every_stage(sphere):
    points, normals = sphere
    events = []
    pc.mesh(points, normals, progress=events.append)
    stages = [e.stage for e in events]
    assert "sampling" in stages and "extraction" in stages
    assert all(0 <= e.done <= e.total for e in events)
    last = {}
    for e in events:
        last[e.stage] = e
    assert all(e.done == e.total for e in last.values())
    pc.mesh(points, normals, progress=True)  # the built-in bar runs


def test_help_and_docstrings():
    assert "GIL" in pc.MeshingPipeline.run.__doc__
    assert "ball pivoting" in pc.BallPivotingSampler.__doc__
    assert "tile_points" in pc.mesh.__doc__
