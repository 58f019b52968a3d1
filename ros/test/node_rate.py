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
import signal
import socket
import subprocess
import sys
import time
import xmlrpc.client


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(proc):
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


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
    os.makedirs(a.work, exist_ok=True)
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port,
               ROS_IP="127.0.0.1", ROS_HOME=a.work, ROS_LOG_DIR=a.work)
    env.pop("ROS_HOSTNAME", None)
    master = subprocess.Popen([a.rosmaster, "--core", "-p", str(port)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)
    node = None
    try:
        proxy = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
        deadline = time.time() + 30
        while True:
            try:
                proxy.getSystemState("/node_rate")
                break
            except OSError:
                if time.time() > deadline or master.poll() is not None:
                    sys.exit("rosmaster did not come up on port %d" % port)
                time.sleep(0.2)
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
