# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""Shared fixtures of the Python tests (run by ctest: python_tests, python_tests_data).

Data tests (marker "data") read the shared data folder CMake gives in
PCL_CONSENSUS_TEST_DATA_DIR: they skip only when that folder does not exist (a user's
checkout); when it exists a missing or unreadable file is a failure, never a skip.
"""

import os
import pathlib

import numpy as np
import pytest


def pytest_configure(config):
    config.addinivalue_line("markers", "data: needs the shared data folder")


@pytest.fixture(scope="session")
def data_dir():
    path = os.environ.get("PCL_CONSENSUS_TEST_DATA_DIR", "")
    if not path or not os.path.isdir(path):
        pytest.skip("shared data folder not found (PCL_CONSENSUS_TEST_DATA_DIR=%r)" % path)
    return pathlib.Path(path)


@pytest.fixture(scope="session")
def bunny_path(data_dir):
    path = data_dir / "bunny_34834_normals.ply"
    assert path.is_file(), "%s missing although the data folder exists" % path
    return path


@pytest.fixture(scope="session")
def mesh_app():
    app = os.environ.get("PCL_CONSENSUS_MESH_APP", "")
    if not app:
        pytest.skip("pcl_consensus_mesh is not built (PCL_CONSENSUS_BUILD_APPS=OFF)")
    assert os.access(app, os.X_OK), "pcl_consensus_mesh not found at %s" % app
    return app


def fibonacci_sphere(n, radius=1.0, jitter=0.0, seed=1):
    """n points spread evenly on a sphere (golden-angle spiral), outward unit normals;
    jitter moves each point along its normal by a seeded uniform fraction of the
    spacing."""
    i = np.arange(n, dtype=np.float64) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = i * np.pi * (3.0 - np.sqrt(5.0))
    normals = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    points = radius * normals
    if jitter:
        spacing = radius * np.sqrt(4.0 * np.pi / n)
        rng = np.random.default_rng(seed)
        points = points + normals * rng.uniform(-jitter, jitter, (n, 1)) * spacing
    return points, normals


def depth_frame(height=60, width=80, seed=2):
    """An organized (H, W, 3) frame seen from the origin: a tilted plane with a bump,
    a rectangle of NaN pixels (a shadow) and a few random invalid pixels."""
    rows, cols = np.mgrid[0:height, 0:width].astype(np.float64)
    f = 100.0
    x = (cols - width / 2) / f
    y = (rows - height / 2) / f
    depth = 2.0 + 0.3 * x + 0.1 * np.exp(-((x * 5) ** 2 + (y * 5) ** 2))
    frame = np.stack([x * depth, y * depth, depth], axis=2)
    frame[10:20, 30:45] = np.nan
    rng = np.random.default_rng(seed)
    frame[rng.integers(0, height, 30), rng.integers(0, width, 30)] = np.nan
    return frame


@pytest.fixture(scope="session")
def sphere():
    return fibonacci_sphere(4000)
