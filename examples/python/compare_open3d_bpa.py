#!/usr/bin/env python3
# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""Meshes a cloud with pcl_consensus's default and with Open3D's ball pivoting
(create_from_point_cloud_ball_pivoting) at three radii, and prints one row per run:
time, vertex coverage (points on some face), pieces (edge-connected components),
boundary loops and non-manifold edges, all measured by the same report
(pcl_consensus.mesh_report).

    PYTHONPATH=build/python python3 examples/python/compare_open3d_bpa.py \\
        ../shared/data/bunny_34834_normals.ply

Needs python3-open3d. The radii are 1, 2 and 3 times Open3D's mean nearest-neighbour
distance, the usual recipe; a last row runs the three together, as Open3D's docs do.
"""

import argparse
import sys
import time

import numpy as np
import open3d as o3d

import pcl_consensus as pc


def row(name, seconds, points, faces):
    r = pc.mesh_report(points, faces, intersections=False, roughness=False)
    print("%-34s %8.2f %9.2f%% %7d %8d %10d %9d" % (
        name, seconds, 100.0 * r["vertex_coverage"], r["components"], r["boundary_loops"],
        r["nonmanifold_edges"], r["faces"]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cloud", nargs="?", default="../shared/data/bunny_34834_normals.ply",
                        help="a cloud with normals (PLY, PCD, XYZ); default the shared bunny")
    parser.add_argument("--threads", type=int, default=0, help="0 = all cores")
    args = parser.parse_args()

    cloud = o3d.io.read_point_cloud(args.cloud)
    if not cloud.has_points():
        sys.exit("cannot read %s" % args.cloud)
    if not cloud.has_normals():  # BPA needs normals; ours would estimate them
        cloud.estimate_normals()
        cloud.orient_normals_consistent_tangent_plane(16)
    points = np.asarray(cloud.points)
    spacing = float(np.mean(cloud.compute_nearest_neighbor_distance()))

    print("%s: %d points, mean spacing %.4g" % (args.cloud, len(points), spacing))
    print("%-34s %8s %10s %7s %8s %10s %9s" % (
        "method", "time s", "coverage", "pieces", "loops", "nonmanif.", "faces"))

    start = time.perf_counter()
    ours = pc.mesh(cloud, threads=args.threads, report="none")
    row("pcl_consensus.mesh (default)", time.perf_counter() - start, points, ours.faces)

    radii_sets = [[f * spacing] for f in (1.0, 2.0, 3.0)] + [[f * spacing for f in (1.0, 2.0, 3.0)]]
    for radii in radii_sets:
        start = time.perf_counter()
        mesh = o3d.geometry.TriangleMesh.create_from_point_cloud_ball_pivoting(
            cloud, o3d.utility.DoubleVector(radii))
        seconds = time.perf_counter() - start
        # Open3D's BPA keeps the cloud's points as vertices, in order: faces index them.
        assert len(mesh.vertices) == len(points)
        faces = np.asarray(mesh.triangles)
        label = "open3d BPA r = " + ", ".join("%.2gs" % (r / spacing) for r in radii)
        row(label, seconds, points, faces)


if __name__ == "__main__":
    main()
