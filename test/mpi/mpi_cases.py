#!/usr/bin/env python3
# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""pcl_consensus_mesh_mpi end to end (issue 16), one ctest entry per case:

generated  a generated cloud (example_generate_big_cloud): the OUTPUT of mpirun -np 1..4
           is byte-identical to pcl_consensus_mesh --method tiled with the same options
data       the same on the top fifth of the shared scans (72k points) for -np 2 and 3
           (1 and 4 are the generated and scans cases' share), SKIPPED: when the data
           folder is absent
scans      the whole shared scans (362k points): -np 4 against the single-process mesh
           (made with 2 threads: the same bytes), SKIPPED: when the data is absent
fault      rank 1 SIGKILLs itself after its first cell: mpirun exits non-zero, a line
           names rank 1 and the signal, no OUTPUT (nor its temporary) is left
errors     usage and input errors (also one every rank meets in the pipeline): exit 2 / 3
           and one line, printed once (rank 0)

Open MPI runs with --oversubscribe (2 cores here, up to 4 ranks) and, as root (CI),
with OMPI_ALLOW_RUN_AS_ROOT*.
"""
import argparse
import os
import shutil
import subprocess
import sys


def mpirun_env():
    env = dict(os.environ)
    if os.geteuid() == 0:
        env["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
        env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    env.pop("PCL_CONSENSUS_MPI_KILL_RANK", None)
    return env


def run(cmd, env=None, timeout=600):
    p = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def same_bytes(a, b):
    with open(a, "rb") as fa, open(b, "rb") as fb:
        return fa.read() == fb.read()


def compare_ranks(args, cloud, options, tag, ranks_list=(1, 2, 3, 4), ref_options=None):
    """The single-process reference, then np 1..4: identical bytes. The reference may
    run with other thread counts (ref_options): the tiled mesh is the same for any."""
    ref = os.path.join(args.work, tag + "_reference.ply")
    code, _, err = run([args.mesh, cloud, ref, "--method", "tiled"]
                       + (ref_options if ref_options is not None else options))
    if code != 0:
        fail("pcl_consensus_mesh exited %d: %s" % (code, err))
    for ranks in ranks_list:
        out = os.path.join(args.work, "%s_np%d.ply" % (tag, ranks))
        if os.path.exists(out):
            os.remove(out)
        env = mpirun_env()
        code, _, err = run([args.mpirun, "--oversubscribe", "-np", str(ranks), args.app,
                            cloud, out] + options, env=env)
        if code != 0:
            fail("-np %d exited %d: %s" % (ranks, code, err))
        if not same_bytes(ref, out):
            fail("-np %d: %s differs from the single-process %s" % (ranks, out, ref))
        # Every rank reports its share; the cells are dealt out over all of them.
        lines = [l for l in err.splitlines() if " of %d: " % ranks in l and "cells (" in l]
        if len(lines) != ranks:
            fail("-np %d: expected %d rank lines on stderr, got: %s" % (ranks, ranks, err))
        if ranks > 1 and any(l.split(": ")[2].startswith("0 cells") for l in lines):
            fail("-np %d: a rank meshed no cell: %s" % (ranks, err))
        print("np %d: byte-identical (%d bytes)" % (ranks, os.path.getsize(out)))


def case_generated(args):
    cloud = os.path.join(args.work, "mpi_generated.ply")
    code, _, err = run([args.generator, cloud, "20000", "7"])
    if code != 0:
        fail("generator exited %d: %s" % (code, err))
    compare_ranks(args, cloud, ["--tile-points", "3000", "--threads", "1"], "generated")


def crop_scans(packed, path):
    """The top fifth (by y) of the shared scans, 72,455 points: real overlapping scan
    layers (the run denoises them), five times faster than the whole cloud."""
    import numpy as np
    raw = subprocess.run(["xz", "-dc", packed], stdout=subprocess.PIPE, check=True).stdout
    end = raw.index(b"end_header\n") + len(b"end_header\n")
    header = raw[:end].decode()
    if "element vertex" not in header or header.count("property float") != 6:
        fail("unexpected header in %s: %s" % (packed, header))
    points = np.frombuffer(raw[end:], dtype="<f4").reshape(-1, 6)
    top = points[points[:, 1] > np.quantile(points[:, 1], 0.8)]
    lines = ["ply", "format binary_little_endian 1.0", "element vertex %d" % len(top)]
    lines += ["property float " + n for n in ("x", "y", "z", "nx", "ny", "nz")]
    with open(path + ".part", "wb") as f:
        f.write(("\n".join(lines + ["end_header"]) + "\n").encode())
        f.write(top.astype("<f4").tobytes())
    os.replace(path + ".part", path)


def case_data(args):
    packed = os.path.join(args.data, "bunny_scans_362272_normals.ply.xz")
    if not os.path.exists(packed):
        print("SKIPPED: %s is absent" % packed)
        return
    cloud = os.path.join(args.work, "mpi_scans_top.ply")
    crop_scans(packed, cloud)
    compare_ranks(args, cloud, args.data_options.split(), "scans", ranks_list=(2, 3))


def case_scans(args):
    """The whole shared scans (362,272 points, 25 cells at --tile-points 15000): -np 4
    against the single-process mesh (made with 2 threads, the same bytes)."""
    packed = os.path.join(args.data, "bunny_scans_362272_normals.ply.xz")
    if not os.path.exists(packed):
        print("SKIPPED: %s is absent" % packed)
        return
    cloud = os.path.join(args.work, "mpi_scans_full.ply")
    with open(cloud + ".part", "wb") as f:
        subprocess.run(["xz", "-dc", packed], stdout=f, check=True)
    os.replace(cloud + ".part", cloud)
    options = args.data_options.split()
    ref_options = list(options)
    if "--threads" in ref_options:
        ref_options[ref_options.index("--threads") + 1] = "2"
    compare_ranks(args, cloud, options, "scans_full", ranks_list=(4,),
                  ref_options=ref_options)


def case_fault(args):
    cloud = os.path.join(args.work, "mpi_fault.ply")
    code, _, err = run([args.generator, cloud, "20000", "3"])
    if code != 0:
        fail("generator exited %d: %s" % (code, err))
    out_dir = os.path.join(args.work, "mpi_fault_out")
    shutil.rmtree(out_dir, ignore_errors=True)
    os.makedirs(out_dir)
    out = os.path.join(out_dir, "mesh.ply")
    env = mpirun_env()
    env["PCL_CONSENSUS_MPI_KILL_RANK"] = "1"
    code, _, err = run([args.mpirun, "--oversubscribe", "-np", "3", args.app, cloud, out,
                        "--tile-points", "3000", "--threads", "1"], env=env)
    if code == 0:
        fail("a killed rank gave exit 0: %s" % err)
    named = [l for l in err.splitlines()
             if "rank 1" in l and ("signal 9" in l or "Killed" in l)]
    if not named:
        fail("no line names rank 1 and its signal: %s" % err)
    left = os.listdir(out_dir)
    if left:
        fail("files left behind by the failed job: %s" % left)
    print("killed rank 1: exit %d, '%s', no OUTPUT" % (code, named[0].strip()))


def case_errors(args):
    cloud = os.path.join(args.work, "mpi_errors_missing.ply")
    out = os.path.join(args.work, "mpi_errors_out.ply")
    if os.path.exists(out):
        os.remove(out)
    two = os.path.join(args.work, "mpi_errors_two.ply")
    with open(two, "w") as f:  # every rank finds too few points: still one line
        f.write("ply\nformat ascii 1.0\nelement vertex 2\n"
                + "".join("property float %s\n" % n for n in ("x", "y", "z", "nx", "ny", "nz"))
                + "end_header\n0 0 0 0 0 1\n1 0 0 0 0 1\n")
    checks = [
        ([cloud, out], 3, "mpi_errors_missing.ply"),
        ([two, out], 3, "only 2 finite points"),
        ([cloud, out, "--tile-points", "nope"], 2, "--tile-points"),
        ([cloud, out, "--method", "consensus"], 2, "only --method tiled"),
        ([cloud, out, "--from-meshes", "a.ply"], 2, "--from-meshes"),
    ]
    for extra, want, needle in checks:
        code, _, err = run([args.mpirun, "--oversubscribe", "-np", "2", args.app] + extra,
                           env=mpirun_env())
        lines = [l for l in err.splitlines() if l.startswith("pcl_consensus_mesh_mpi:")]
        if code != want or len(lines) != 1 or needle not in lines[0]:
            fail("%s: expected exit %d and one line with '%s', got %d: %s"
                 % (extra, want, needle, code, err))
        if os.path.exists(out):
            fail("%s: OUTPUT written" % extra)
        print("%s: exit %d, %s" % (" ".join(extra[2:]) or "missing input", code, lines[0]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case", choices=["generated", "data", "scans", "fault", "errors"])
    ap.add_argument("--app", required=True)
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--generator", required=True)
    ap.add_argument("--mpirun", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--data-options", default="--tile-points 15000 --threads 1")
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    {"generated": case_generated, "data": case_data, "scans": case_scans,
     "fault": case_fault, "errors": case_errors}[args.case](args)
    print("PASS")


if __name__ == "__main__":
    main()
