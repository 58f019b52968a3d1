#!/usr/bin/python3
"""Node rate benchmark (not a test): starts `rosmaster --core` on a free loopback port,
starts pcl_consensus_mesh_node as /mesher with its defaults (plus any node parameters
given after --), plays FRAME at --hz for --seconds with bench_node_stream and prints its
table; ends the node and the master by their pids.

  node_rate.py --node NODE --client BENCH_NODE_STREAM --frame FRAME.pcd
               [--hz 30] [--seconds 20] [--work DIR] [-- _threads:=2 ...]
"""
import argparse
import os
import subprocess
import sys
import time

from local_master import start_master, stop


def main():
    argv = sys.argv[1:]
    params = []
    if "--" in argv:
        params = argv[argv.index("--") + 1:]
        argv = argv[:argv.index("--")]
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True)
    ap.add_argument("--client", required=True)
    ap.add_argument("--frame", required=True)
    ap.add_argument("--hz", default="30")
    ap.add_argument("--seconds", default="20")
    ap.add_argument("--work", default="/tmp/pcl_consensus_node_rate")
    ap.add_argument("--rosmaster", default="/usr/bin/rosmaster")
    a = ap.parse_args(argv)
    try:
        master, env = start_master(a.rosmaster, a.work, "/node_rate")
    except RuntimeError as e:
        sys.exit("%s" % e)
    node = None
    try:
        log = open(os.path.join(a.work, "node.log"), "w")
        node = subprocess.Popen([a.node, "__name:=mesher"] + params, env=env, stdout=log,
                                stderr=subprocess.STDOUT, start_new_session=True)
        def cpu():  # the node's user + system CPU seconds so far
            with open("/proc/%d/stat" % node.pid) as f:
                fields = f.read().rsplit(")", 1)[1].split()
            return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        time.sleep(3)  # the node's start-up (parameters, subscriptions)
        before = cpu()
        client = subprocess.run([a.client, a.frame, "--hz", a.hz, "--seconds", a.seconds],
                                env=env, timeout=float(a.seconds) + 120,
                                capture_output=True, text=True)
        used = cpu() - before
        sys.stdout.write(client.stdout)
        sys.stderr.write(client.stderr)
        meshed = [l for l in client.stdout.splitlines() if l.startswith("(meshed ")]
        if meshed:
            n = float(meshed[0].split()[1])
            print("node CPU: %.2f s over the stream, %.3f s per meshed frame "
                  "(load average %.1f)" % (used, used / max(n, 1.0), os.getloadavg()[0]))
        return client.returncode
    finally:
        if node is not None:
            stop(node)
        stop(master)


if __name__ == "__main__":
    sys.exit(main())
