#!/usr/bin/env python3
# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""Overhead of the Python call: pcl_consensus.mesh() wall time (array conversion, the
watched worker thread, faces mapped to input indices) against the C++ pipeline's time,
measured two ways, interleaved and repeated:

- app: pcl_consensus_mesh on the same file, its --report's total_seconds minus its own
  read and write stages (MeshingPipeline::run's stages as the app times them; the few
  microseconds between stages are not counted, so this ratio errs against Python);
- in-process: MeshingPipeline::run alone on the already converted cloud in this
  process's main thread, without the GIL (_core._time_pipeline);

and, robust to the noise of a shared machine, the time the Python call adds in absolute
terms: its wall time minus the library's own stages of the same run, less the same
difference of the in-process run (MeshingPipeline::run's own work between its timed
stages, e.g. dropping non-finite points); what remains is the conversion, the worker
thread, the faces' mapping and the arrays.

    PYTHONPATH=build/python python3 python/benchmarks/overhead.py --repeat 5 \\
        --app build/apps/pcl_consensus_mesh ../shared/data/bunny_34834_normals.ply

A benchmark, not a test (timing is noisy on a shared machine: compare the ratios).
"""

import argparse
import json
import lzma
import os
import statistics
import subprocess
import tempfile
import time

import pcl_consensus as pc
from pcl_consensus import _core


def app_pipeline_seconds(app, path, threads, work):
    report = os.path.join(work, "report.json")
    subprocess.run([app, path, os.path.join(work, "mesh.ply"), "--report", report,
                    "--quiet", "--threads", str(threads)], check=True)
    with open(report) as f:
        r = json.load(f)
    stages = r["stage_seconds"]
    return r["total_seconds"] - stages.get("read", 0.0) - stages.get("write", 0.0), r["faces"]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("clouds", nargs="+")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--app", default="build/apps/pcl_consensus_mesh")
    args = parser.parse_args()
    options = pc.PipelineOptions(threads=args.threads)
    print("%-32s %8s %9s %9s %9s %8s %8s %9s" % (
        "cloud", "points", "python s", "app s", "in-proc s", "py/app", "py/in-p",
        "added ms"))
    with tempfile.TemporaryDirectory() as work:
        for path in args.clouds:
            if path.endswith(".xz"):  # the app reads the decompressed file too
                plain = os.path.join(work, os.path.basename(path[:-3]))
                with lzma.open(path) as f, open(plain, "wb") as out:
                    out.write(f.read())
                path = plain
            points, normals, _ = pc.read_cloud(path, keep_non_finite=True)
            n = points.size // 3
            vs_app, vs_inproc, added = [], [], []
            for i in range(args.repeat):
                runs = ["python", "app", "inproc"]
                runs = runs[i % 3:] + runs[:i % 3]  # rotate: no run always goes first
                t = {}
                for which in runs:
                    if which == "python":
                        start = time.perf_counter()
                        result = pc.mesh(points, normals, threads=args.threads)
                        t[which] = time.perf_counter() - start
                        faces = len(result.faces)
                        stages = result.report["stage_seconds"]
                        library = sum(v for k, v in stages.items()
                                      if k not in ("convert", "output"))
                        py_gap = t[which] - library
                    elif which == "app":
                        t[which], app_faces = app_pipeline_seconds(args.app, path,
                                                                   args.threads, work)
                    else:
                        t[which], inproc_faces, inproc_stages = _core._time_pipeline(
                            points, normals, options, "full")
                assert faces == app_faces == inproc_faces
                added.append(1000.0 * (py_gap - (t["inproc"] - inproc_stages)))
                vs_app.append(t["python"] / t["app"])
                vs_inproc.append(t["python"] / t["inproc"])
                print("%-32s %8d %9.3f %9.3f %9.3f %8.4f %8.4f %9.2f" % (
                    os.path.basename(path), n, t["python"], t["app"], t["inproc"],
                    vs_app[-1], vs_inproc[-1], added[-1]))
            print("%-32s median python/app %.4f (%.4f..%.4f), python/in-process %.4f "
                  "(%.4f..%.4f), added %.2f ms (%.2f..%.2f), %d runs" % (
                      os.path.basename(path), statistics.median(vs_app), min(vs_app),
                      max(vs_app), statistics.median(vs_inproc), min(vs_inproc),
                      max(vs_inproc), statistics.median(added), min(added), max(added),
                      len(vs_app)))


if __name__ == "__main__":
    main()
