#!/usr/bin/python3
"""Live test of pcl_consensus_mesh_node (ctest ros_live): starts `rosmaster --core` on a
free loopback port, checks that a bad parameter makes the node exit 2 with one line naming
it, starts the node as /mesher (or, with --nodelet, a nodelet manager with
pcl_consensus/MeshNodelet loaded as /mesher, found through AMENT_PREFIX_PATH) (~method bpa: the live checks are about transport, not the
sampler, and BPA meshes the Kinect frame in seconds; the default sampler is covered by
test_ros_conversions), runs the client test_ros_live against it, and ends the node and
the master by their pids. Every wait has a timeout; nothing is left running.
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


def stop(proc, name):
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)
    return proc.returncode


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True)
    ap.add_argument("--client", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--rosmaster", default="/usr/bin/rosmaster")
    ap.add_argument("--nodelet", default="",
                    help="run pcl_consensus/MeshNodelet in this nodelet manager binary "
                    "instead of the node (the client's Bunny and bad-message cases)")
    ap.add_argument("--prefix", default="", help="AMENT_PREFIX_PATH entry of the plugin")
    a = ap.parse_args()
    if not os.path.exists(a.rosmaster):
        print("SKIPPED: %s absent (python3-rosmaster)" % a.rosmaster)
        return 0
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
                proxy.getSystemState("/ros_live")
                break
            except OSError:
                if time.time() > deadline or master.poll() is not None:
                    sys.exit("FAIL: rosmaster did not come up on port %d" % port)
                time.sleep(0.2)

        # a bad parameter: exit 2, one ROS_ERROR line naming it
        bad = subprocess.run([a.node, "__name:=bad", "_method:=nonsense"], env=env,
                             capture_output=True, text=True, timeout=60)
        if bad.returncode != 2 or "~method" not in bad.stderr:
            sys.exit("FAIL: bad ~method: exit %d, stderr %r" % (bad.returncode, bad.stderr))
        bad = subprocess.run([a.node, "__name:=bad2", "_sensor_origin:=[1, 2]"], env=env,
                             capture_output=True, text=True, timeout=60)
        if bad.returncode != 2 or "~sensor_origin" not in bad.stderr:
            sys.exit("FAIL: bad ~sensor_origin: exit %d, %r" % (bad.returncode, bad.stderr))
        bad = subprocess.run([a.node, "__name:=bad3", "_report:=sometimes"], env=env,
                             capture_output=True, text=True, timeout=60)
        if bad.returncode != 2 or "~report" not in bad.stderr:
            sys.exit("FAIL: bad ~report: exit %d, %r" % (bad.returncode, bad.stderr))

        node_log = open(os.path.join(a.work, "node.log"), "w")
        params = ["_method:=bpa", "_threads:=2", "_max_points:=400000"]
        client_args = [a.client]
        loader = None
        if a.nodelet:
            env["AMENT_PREFIX_PATH"] = a.prefix + ":" + env.get("AMENT_PREFIX_PATH", "/usr")
            node = subprocess.Popen([a.nodelet, "manager", "__name:=manager"], env=env,
                                    stdout=node_log, stderr=subprocess.STDOUT,
                                    start_new_session=True)
            loader = subprocess.Popen([a.nodelet, "load", "pcl_consensus/MeshNodelet",
                                       "manager", "__name:=mesher"] + params, env=env,
                                      stdout=node_log, stderr=subprocess.STDOUT,
                                      start_new_session=True)
            client_args.append("--gtest_filter=RosLive.Bunny:RosLive.BadMessages*")
        else:
            node = subprocess.Popen([a.node, "__name:=mesher"] + params, env=env,
                                    stdout=node_log, stderr=subprocess.STDOUT,
                                    start_new_session=True)
        client = subprocess.run(client_args, env=dict(env, NODE_PID=str(node.pid)),
                                timeout=1500)
        if loader is not None:
            stop(loader, "nodelet loader")
        alive = node.poll() is None
        rc_node = stop(node, "node")
        if not alive:
            sys.exit("FAIL: the node died (exit %s), see %s/node.log" % (rc_node, a.work))
        if client.returncode != 0:
            sys.exit("FAIL: test_ros_live exit %d (node log: %s/node.log)" % (
                client.returncode, a.work))
        print("ros_live: node served every case and stopped cleanly (exit %d)" % rc_node)
        return 0
    finally:
        if node is not None:
            stop(node, "node")
        stop(master, "rosmaster")


if __name__ == "__main__":
    sys.exit(main())
