# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""Bad input raises TypeError / ValueError with the library's message, never a crash."""

import os
import subprocess
import sys

import numpy as np
import pytest

import pcl_consensus as pc
from conftest import fibonacci_sphere


@pytest.fixture(scope="module")
def small():
    return fibonacci_sphere(500)


def test_array_types_and_shapes(small):
    points, normals = small
    with pytest.raises(TypeError, match="float32 or float64"):
        pc.mesh(points.astype(np.int64))
    with pytest.raises(TypeError, match="float32 or float64"):
        pc.mesh(points.astype(np.float16))
    with pytest.raises(TypeError, match="NumPy array"):
        pc.mesh("points")
    with pytest.raises(TypeError, match="NumPy array"):
        pc.mesh(None)
    with pytest.raises(ValueError, match=r"shape \(N, 3\) or \(H, W, 3\), got \(500, 2\)"):
        pc.mesh(points[:, :2])
    with pytest.raises(ValueError, match="shape"):
        pc.mesh(points.ravel())
    with pytest.raises(ValueError, match="normals must have the shape of points"):
        pc.mesh(points, normals[:10])
    with pytest.raises(TypeError, match="normals must be float32"):
        pc.mesh(points, normals.astype(np.int32))


def test_too_few_or_no_finite_points():
    with pytest.raises(ValueError):
        pc.mesh(np.zeros((0, 3)))
    with pytest.raises(ValueError):
        pc.mesh(np.full((100, 3), np.nan))
    with pytest.raises((ValueError, pc.NoMeshError)):
        pc.mesh(np.zeros((2, 3)))


def test_option_errors_are_the_tables(small, mesh_app):
    points, normals = small
    with pytest.raises(TypeError, match="unknown option tile_pointz"):
        pc.mesh(points, normals, tile_pointz=100)
    with pytest.raises(TypeError, match="invalid value type"):
        pc.mesh(points, normals, k=object())
    # Value and combination messages: the app's, with the option spelled as in Python.
    cases = [
        ({"tile_points": 5}, ["--tile-points", "5"]),
        ({"method": "poisson"}, ["--method", "poisson"]),
        ({"pairs": "maybe"}, ["--pairs", "maybe"]),
        ({"radii": [1.0, -2.0]}, ["--radii", "1.0,-2.0"]),
        ({"threads": -1}, ["--threads", "-1"]),
        ({"tile_points": 1000}, ["--tile-points", "1000"]),  # needs method tiled
        ({"method": "bpa", "k": 20}, ["--method", "bpa", "--k", "20"]),
    ]
    for kwargs, argv in cases:
        with pytest.raises(ValueError) as caught:
            pc.mesh(points, normals, **kwargs)
        app = subprocess.run([mesh_app, "in.ply", "out.ply"] + argv,
                             capture_output=True, text=True)
        assert app.returncode == 2
        expected = app.stderr.strip().removeprefix("pcl_consensus_mesh: ")
        expected = expected.removesuffix(" (see --help)")
        for name in kwargs:
            expected = expected.replace("for --" + name.replace("_", "-"), "for " + name)
        assert str(caught.value) == expected


def test_progress_callback_exception_stops_the_run(small):
    points, normals = small

    class Stop(Exception):
        pass

    def progress(event):
        if event.stage == "sampling":
            raise Stop("from the callback")

    with pytest.raises(Stop, match="from the callback"):
        pc.mesh(points, normals, progress=progress)
    with pytest.raises(TypeError, match="progress must be"):
        pc.mesh(points, normals, progress=42)


def test_report_level_and_verbosity_values(small):
    points, normals = small
    with pytest.raises(ValueError, match="invalid report level"):
        pc.mesh(points, normals, report="all")
    with pytest.raises(ValueError, match="invalid verbosity"):
        pc.set_verbosity("loud")


def test_classes_reject_bad_settings(small):
    points, normals = small
    with pytest.raises(TypeError, match="unexpected keyword argument 'radius'"):
        pc.BallPivotingSampler(radius=3)
    with pytest.raises(ValueError, match="invalid value 'circle' for spacing"):
        pc.BallPivotingSampler(spacing="circle")
    with pytest.raises(ValueError, match="needs consistently oriented normals"):
        pc.ConsensusReconstruction().reconstruct(points, None)
    # A sampler setting out of range: the library refuses, no mesh, no crash.
    with pytest.raises(pc.NoMeshError):
        pc.ConsensusReconstruction(samplers=[pc.TangentDelaunaySampler(k=2)]).reconstruct(
            points, normals)
    with pytest.raises(ValueError, match="index 500"):
        pc.mesh_report(points, np.array([[0, 1, 500]]))


def test_io_errors(tmp_path):
    with pytest.raises(ValueError, match="nope.ply"):
        pc.read_cloud(str(tmp_path / "nope.ply"))
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000\n"
                    b"property float x\nend_header\n\x00")
    with pytest.raises(ValueError):
        pc.read_cloud(str(bad))
    with pytest.raises(ValueError):
        pc.write_mesh(str(tmp_path / "x.unknown"), np.zeros((3, 3)), np.array([[0, 1, 2]]))


def test_out_of_memory_is_a_memory_error():
    # Under an address-space limit (a child process: the limit is process-wide) a run
    # that cannot allocate raises MemoryError with the app's advice, never a crash.
    code = """
import os, resource, sys
sys.path.insert(0, %r)
from conftest import fibonacci_sphere
import pcl_consensus as pc
points, normals = fibonacci_sphere(300000)
with open('/proc/self/status') as f:
    vm = int([l for l in f if l.startswith('VmSize')][0].split()[1]) * 1024
resource.setrlimit(resource.RLIMIT_AS, (vm + 300 * 2**20, resource.RLIM_INFINITY))
try:
    pc.mesh(points, normals)
except MemoryError as e:
    print('MemoryError:', e)
""" % os.path.dirname(os.path.abspath(__file__))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert "MemoryError: out of memory meshing the input (try method='tiled'" in out.stdout
