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
import subprocess
import sys

from local_master import start_master, stop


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
    try:
        master, env = start_master(a.rosmaster, a.work, "/ros_live")
    except RuntimeError as e:
        sys.exit("FAIL: %s" % e)
    node = None
    try:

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
            stop(loader)
        alive = node.poll() is None
        rc_node = stop(node)
        if not alive:
            sys.exit("FAIL: the node died (exit %s), see %s/node.log" % (rc_node, a.work))
        if client.returncode != 0:
            sys.exit("FAIL: test_ros_live exit %d (node log: %s/node.log)" % (
                client.returncode, a.work))
        print("ros_live: node served every case and stopped cleanly (exit %d)" % rc_node)
        return 0
    finally:
        if node is not None:
            stop(node)
        stop(master)


if __name__ == "__main__":
    sys.exit(main())
