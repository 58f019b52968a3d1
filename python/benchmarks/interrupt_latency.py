#!/usr/bin/env python3
# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""How long Ctrl-C takes to end a run: SIGINT is sent at several times into a run on a
generated 400k-point sphere; prints the stage running then and the time from the signal
to the KeyboardInterrupt.

    PYTHONPATH=build/python python3 python/benchmarks/interrupt_latency.py [--method tiled]
"""

import argparse
import os
import signal
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from conftest import fibonacci_sphere  # noqa: E402

import pcl_consensus as pc  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--points", type=int, default=400_000)
    parser.add_argument("--method", default="consensus")
    parser.add_argument("--at", type=float, nargs="+", default=[0.5, 2.0, 4.0, 8.0, 12.0])
    args = parser.parse_args()
    signal.signal(signal.SIGINT, signal.default_int_handler)
    points, normals = fibonacci_sphere(args.points, jitter=0.2)
    print("%8s %-12s %10s" % ("at s", "stage", "latency s"))
    for at in args.at:
        stage, sent = ["-"], []

        def progress(event):
            stage[0] = event.stage

        def interrupt():
            sent.append((time.monotonic(), stage[0]))
            os.kill(os.getpid(), signal.SIGINT)

        timer = threading.Timer(at, interrupt)
        timer.start()
        try:
            pc.mesh(points, normals, method=args.method, progress=progress, report="none")
            print("%8.1f finished before the signal" % at)
        except KeyboardInterrupt:
            print("%8.1f %-12s %10.2f" % (at, sent[0][1], time.monotonic() - sent[0][0]))
        timer.cancel()


if __name__ == "__main__":
    main()
