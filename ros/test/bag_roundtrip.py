#!/usr/bin/python3
"""Bag round trip of pcl_consensus_bag (ctest ros_bag_roundtrip), no master needed.

Writes an input bag with python3-rosbag as `rosbag record` would (sensor_msgs/PointCloud2
on /cloud, other topics beside it): three spheres of different sizes and stamps, one
organized with NaN pixels and no normals. Runs the converter both ways it is spelled
(pcl_consensus_bag IN OUT, and --bag IN OUT), reads the output bag back and checks: one
pcl_msgs/PolygonMesh per cloud, same header stamps, frame ids and bag times, every mesh
closed, edge-manifold and consistently oriented (each directed edge once, its twin
present), outward where normals were given, toward --sensor-origin where estimated. Then the error paths: a bad cloud in the bag (exit 4, the others
written), a missing topic (exit 3), an unreadable bag (3), bad usage (2).
"""
import argparse
import math
import os
import struct
import subprocess
import sys

import rosbag
import rospy
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import String


def sphere(n, radius, centre):
    """Fibonacci sphere: n points, outward normals."""
    golden = math.pi * (3.0 - math.sqrt(5.0))
    pts = []
    for i in range(n):
        z = 1.0 - (2.0 * i + 1.0) / n
        r = math.sqrt(max(0.0, 1.0 - z * z))
        x, y = r * math.cos(golden * i), r * math.sin(golden * i)
        pts.append((centre[0] + radius * x, centre[1] + radius * y, centre[2] + radius * z,
                    x, y, z))
    return pts


def cloud_msg(pts, stamp, normals=True, width=None, height=1):
    msg = PointCloud2()
    msg.header.stamp = stamp
    msg.header.frame_id = "lidar"
    names = ["x", "y", "z"] + (["normal_x", "normal_y", "normal_z"] if normals else [])
    msg.fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                  for i, n in enumerate(names)]
    msg.point_step = 4 * len(names) + 4  # + 4 bytes of padding
    msg.width = width or len(pts)
    msg.height = height
    msg.row_step = msg.point_step * msg.width
    msg.is_bigendian = False
    msg.is_dense = False
    data = bytearray()
    for p in pts:
        data += struct.pack("<%df" % len(names), *p[:len(names)]) + b"\0\0\0\0"
    msg.data = bytes(data)
    return msg


def check_mesh(mesh, label):
    c = mesh.cloud
    names = [f.name for f in c.fields]
    assert names[:6] == ["x", "y", "z", "normal_x", "normal_y", "normal_z"], names
    n = c.width * c.height
    pos = [struct.unpack_from("<3f", c.data, i * c.point_step) for i in range(n)]
    assert mesh.polygons, label + ": no faces"
    directed = set()
    for poly in mesh.polygons:
        v = poly.vertices
        assert len(v) == 3 and len(set(v)) == 3, (label, v)
        for a, b in ((v[0], v[1]), (v[1], v[2]), (v[2], v[0])):
            assert (a, b) not in directed, "%s: edge %d-%d used twice in one direction" % (
                label, a, b)
            directed.add((a, b))
    boundary = sum(1 for (a, b) in directed if (b, a) not in directed)
    # outward: the signed volume of a closed, outward mesh is positive
    vol = 0.0
    for poly in mesh.polygons:
        a, b, c3 = (pos[i] for i in poly.vertices)
        vol += (a[0] * (b[1] * c3[2] - b[2] * c3[1]) - a[1] * (b[0] * c3[2] - b[2] * c3[0]) +
                a[2] * (b[0] * c3[1] - b[1] * c3[0])) / 6.0
    return boundary, vol


def run(cmd, expect, label):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if p.returncode != expect:
        sys.exit("FAIL %s: exit %d (expected %d)\n%s%s" % (label, p.returncode, expect,
                                                            p.stdout, p.stderr))
    return p


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bag-app", required=True)
    ap.add_argument("--mesh-app", default="")
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    inp = os.path.join(a.work, "in.bag")
    clouds = []
    with rosbag.Bag(inp, "w") as bag:
        for k, (n, r) in enumerate(((600, 1.0), (1500, 2.0), (900, 0.5))):
            stamp = rospy.Time(1700000000 + k, 1000 * k + 7)
            pts = sphere(n, r, (k, 0.0, 5.0))
            if k == 2:  # organized 30 x 30 with NaN pixels, normals to estimate
                pts = [p if i % 11 else (float("nan"),) * 6 for i, p in enumerate(pts)]
                msg = cloud_msg(pts, stamp, normals=False, width=30, height=30)
            else:
                msg = cloud_msg(pts, stamp)
            bag.write("/cloud", msg, t=stamp + rospy.Duration(0, 5))
            bag.write("/chatter", String(data="not a cloud"), t=stamp)
            clouds.append((msg, stamp + rospy.Duration(0, 5)))

    outs = [os.path.join(a.work, "out.bag")]
    run([a.bag_app, inp, outs[0], "--topic", "/cloud", "--progress",
         "--sensor-origin", "2,0,5"], 0, "pcl_consensus_bag")
    if a.mesh_app:
        outs.append(os.path.join(a.work, "out_mesh_app.bag"))
        run([a.mesh_app, "--bag", inp, "--topic", "/cloud", outs[1], "--output-topic",
             "/mesh", "--sensor-origin", "2,0,5"], 0, "pcl_consensus_mesh --bag")
    for out in outs:
        with rosbag.Bag(out) as bag:
            msgs = list(bag.read_messages())
        assert len(msgs) == 3, (out, len(msgs))
        for k, ((topic, mesh, t), (cloud, bag_time)) in enumerate(zip(msgs, clouds)):
            assert topic in ("/cloud/mesh", "/mesh"), topic
            assert mesh._type == "pcl_msgs/PolygonMesh", mesh._type
            assert mesh.header.stamp == cloud.header.stamp, (mesh.header.stamp,
                                                              cloud.header.stamp)
            assert mesh.cloud.header.stamp == cloud.header.stamp
            assert mesh.header.frame_id == "lidar"
            assert t == bag_time, (t, bag_time)
            boundary, vol = check_mesh(mesh, out)
            assert boundary == 0, "%s: %d boundary edges on a closed sphere" % (out, boundary)
            # given normals point out; the third cloud's normals are estimated and oriented
            # toward --sensor-origin, its centre: that mesh faces inward
            if k < 2:
                assert vol > 0, "%s #%d: mesh oriented inward (volume %g)" % (out, k, vol)
            else:
                assert vol < 0, "%s #%d: not oriented toward the sensor (volume %g)" % (
                    out, k, vol)
        print("ok %s: 3 meshes, stamps kept, closed, manifold, oriented" % out)

    # a bad cloud among good ones: exit 4, the good ones written
    bad_in = os.path.join(a.work, "bad_in.bag")
    with rosbag.Bag(bad_in, "w") as bag:
        bag.write("/cloud", clouds[0][0], t=clouds[0][1])
        nan = cloud_msg([(float("nan"),) * 6] * 10, rospy.Time(5, 0))
        bag.write("/cloud", nan, t=rospy.Time(5, 0))
    bad_out = os.path.join(a.work, "bad_out.bag")
    p = run([a.bag_app, bad_in, bad_out, "--topic", "/cloud"], 4, "bad cloud")
    assert "all 10 points are NaN" in p.stderr, p.stderr
    with rosbag.Bag(bad_out) as bag:
        assert bag.get_message_count() == 1
    run([a.bag_app, inp, bad_out, "--topic", "/nothing"], 3, "missing topic")
    junk = os.path.join(a.work, "junk.bag")
    with open(junk, "wb") as f:
        f.write(b"#ROSBAG V2.0\nnot really")
    run([a.bag_app, junk, bad_out, "--topic", "/cloud"], 3, "unreadable bag")
    run([a.bag_app, inp, bad_out], 2, "no --topic")
    run([a.bag_app, inp, bad_out, "--topic", "/cloud", "--k", "0"], 2, "bad option")
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
