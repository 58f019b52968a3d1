# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""Ctrl-C and request_stop() end a long run within about a second; the GIL is free
meanwhile. The bounds below are hang guards (generous: the machine is shared); the
measured latency is printed (pytest -s) — timing is a benchmark, not an assertion."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import pcl_consensus as pc
from conftest import fibonacci_sphere

HANG_GUARD_SECONDS = 15.0


@pytest.fixture(autouse=True)
def sigint_raises_keyboard_interrupt():
    # Python's own SIGINT handler, as in an interactive session. A process started in
    # the background by a non-interactive shell (ctest's run_reporting_skips.sh)
    # inherits SIGINT ignored, and Python then leaves it ignored.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.fixture(scope="module")
def large():
    # ~30 s of meshing on one core: far longer than any interrupt takes.
    return fibonacci_sphere(400_000, jitter=0.2)


def _later(seconds, action):
    timer = threading.Timer(seconds, action)
    timer.start()
    return timer


def test_sigint_raises_keyboard_interrupt_promptly(large):
    points, normals = large
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = _later(1.0, interrupt)
    try:
        with pytest.raises(KeyboardInterrupt):
            pc.mesh(points, normals, threads=2)
    finally:
        timer.cancel()
    latency = time.monotonic() - sent[0]
    print("SIGINT -> KeyboardInterrupt: %.2f s" % latency)
    assert latency < HANG_GUARD_SECONDS


def test_request_stop_raises_cancelled_and_the_pipeline_runs_again(large):
    points, normals = large
    pipeline = pc.MeshingPipeline(report="none", method="tiled", tile_points=20000)
    asked = []

    def stop():
        asked.append(time.monotonic())
        pipeline.request_stop()

    timer = _later(1.0, stop)
    try:
        with pytest.raises(pc.CancelledError):
            pipeline.run(points, normals)
    finally:
        timer.cancel()
    latency = time.monotonic() - asked[0]
    print("request_stop -> CancelledError: %.2f s" % latency)
    assert latency < HANG_GUARD_SECONDS
    small, small_normals = fibonacci_sphere(2000)
    assert len(pipeline.run(small, small_normals).faces) > 0  # the stop was reset


def test_the_gil_is_released_while_meshing(large):
    points, normals = large
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.01)

    counter = threading.Thread(target=count)
    pipeline = pc.MeshingPipeline(report="none")
    counter.start()
    timer = _later(1.5, pipeline.request_stop)
    try:
        with pytest.raises(pc.CancelledError):
            pipeline.run(points, normals)
    finally:
        done.set()
        counter.join()
        timer.cancel()
    # 1.5 s of meshing: a thread needing the GIL every 10 ms kept running.
    assert len(ticks) > 50


def test_class_runs_are_interruptible_too(large):
    points, normals = large
    cr = pc.ConsensusReconstruction(samplers=[pc.TangentDelaunaySampler()])
    timer = _later(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    try:
        with pytest.raises(KeyboardInterrupt):
            cr.reconstruct(points, normals)
    finally:
        timer.cancel()
    small, small_normals = fibonacci_sphere(2000)
    assert len(cr.reconstruct(small, small_normals).faces) > 0
