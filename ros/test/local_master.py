# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""A rosmaster of the tests' own on a free loopback port (ros_live.py, node_rate.py)."""
import os
import signal
import socket
import subprocess
import time
import xmlrpc.client


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(proc):
    """SIGINT, then kill after 20 s; the exit code."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)
    return proc.returncode


def start_master(rosmaster, work, caller):
    """Starts `rosmaster --core` on a free loopback port with its home and logs in
    \a work; waits (≤ 30 s) until it answers. Returns (process, environment for ROS
    programs talking to it); raises RuntimeError when it does not come up."""
    os.makedirs(work, exist_ok=True)
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port,
               ROS_IP="127.0.0.1", ROS_HOME=work, ROS_LOG_DIR=work)
    env.pop("ROS_HOSTNAME", None)
    master = subprocess.Popen([rosmaster, "--core", "-p", str(port)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)
    proxy = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
    deadline = time.time() + 30
    while True:
        try:
            proxy.getSystemState(caller)
            return master, env
        except OSError:
            if time.time() > deadline or master.poll() is not None:
                stop(master)
                raise RuntimeError("rosmaster did not come up on port %d" % port)
            time.sleep(0.2)
