# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""The classes: samplers, ConsensusReconstruction, TiledConsensusReconstruction."""

import numpy as np
import pytest

import pcl_consensus as pc
from conftest import fibonacci_sphere


@pytest.fixture(scope="module")
def cloud():
    return fibonacci_sphere(3000, jitter=0.1)


def manifold(points, faces):
    r = pc.mesh_report(points, faces)
    return r["nonmanifold_edges"] == 0 and r["nonmanifold_vertices"] == 0 and \
        r["same_direction_halfedge_pairs"] == 0


def test_default_reconstruction_equals_the_pipeline(cloud):
    # The pipeline with kept unit normals and no denoising runs exactly this class.
    points, normals = cloud
    mesh = pc.ConsensusReconstruction().reconstruct(points, normals)
    result = pc.mesh(points, normals, normals_policy="keep", denoise="none", report="none")
    assert np.array_equal(mesh.faces, result.faces)
    assert np.array_equal(mesh.scores, result.scores)
    assert [s for s, _ in mesh.stage_seconds] == ["sampling", "extraction"]


def test_samplers_and_settings(cloud):
    points, normals = cloud
    bpa = pc.BallPivotingSampler(number_of_radii=5, spacing="linear")
    assert bpa.number_of_radii == 5 and bpa.spacing == "linear"
    bpa.percentiles = (0.05, 0.95)
    assert bpa.percentiles == pytest.approx((0.05, 0.95))
    tsd = pc.TangentDelaunaySampler(k=60, seed_cover=1)
    assert (tsd.k, tsd.seed_cover) == (60, 1)
    cr = pc.ConsensusReconstruction(samplers=[bpa, tsd], min_votes=1, score="votes-quality",
                                    threads=2)
    assert cr.score == "votes-quality" and cr.threads == 2
    assert [s.class_name for s in cr.samplers] == ["BallPivotingSampler",
                                                   "TangentDelaunaySampler"]
    mesh = cr.reconstruct(points, normals)
    assert manifold(points, mesh.faces)
    assert len(bpa.sample_radii) == 5 and bpa.number_of_samples == 5
    assert tsd.number_of_samples > 0
    assert cr.candidates > len(mesh.faces)
    assert cr.extraction_stats["added"] > 0
    assert len(np.unique(mesh.faces)) > 0.99 * len(points)


def test_bpa_sweep_matches_the_pipelines(cloud):
    points, normals = cloud
    mesh = pc.ConsensusReconstruction(
        samplers=[pc.BallPivotingSampler(number_of_radii=4)]).reconstruct(points, normals)
    result = pc.mesh(points, normals, sampler="bpa", samples=4, normals_policy="keep",
                     denoise="none", report="none")
    assert np.array_equal(mesh.faces, result.faces)


def test_constraints_are_kept(cloud):
    points, normals = cloud
    first = pc.ConsensusReconstruction().reconstruct(points, normals)
    keep = first.faces[:20]
    cr = pc.ConsensusReconstruction()
    cr.set_constraints(keep, len(points))
    mesh = cr.reconstruct(points, normals)
    assert np.array_equal(mesh.faces[:20], keep)
    assert cr.extraction_stats["constraints_added"] == 20


def test_tiled_reconstruction(cloud):
    points, normals = cloud
    tiled = pc.TiledConsensusReconstruction(target_points_per_cell=800, threads=2)
    tiled.cell = pc.ConsensusReconstruction(samplers=[pc.TangentDelaunaySampler(k=100)])
    mesh = tiled.reconstruct(points, normals)
    assert tiled.cells >= 4
    assert mesh.origins is not None and len(mesh.origins) == len(mesh.faces)
    assert mesh.origins.max() >= tiled.cells  # some faces come from stitches
    assert manifold(points, mesh.faces)
    one = pc.TiledConsensusReconstruction(target_points_per_cell=800, threads=1)
    one.cell = tiled.cell
    assert np.array_equal(one.reconstruct(points, normals).faces, mesh.faces)


def test_organized_grid_sampler_on_a_lattice():
    h, w = 30, 40
    rows, cols = np.mgrid[0:h, 0:w].astype(np.float64)
    points = np.stack([cols * 0.01, rows * 0.01, np.full_like(rows, 1.0)], axis=2)
    points = points.reshape(-1, 3)
    normals = np.tile([0.0, 0.0, -1.0], (len(points), 1))  # toward the origin
    grid = pc.OrganizedGridSampler(steps=[1], depth_jump_ratios=[4.0])
    grid.set_lattice(w, h, np.arange(h * w, dtype=np.uint32))
    cr = pc.ConsensusReconstruction(samplers=[grid], clash_rejection=False,
                                    closing_pairs=False)
    mesh = cr.reconstruct(points, normals)
    assert len(mesh.faces) == 2 * (h - 1) * (w - 1)  # every quad, two triangles
    assert manifold(points, mesh.faces)
