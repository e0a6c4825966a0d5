#!/usr/bin/env python3
"""Converts the first frames of a KITTI-layout sequence into every input format debias reads:
folders of .bin, binary and ASCII PCD, binary and ASCII PLY (each with its own field order and
an extra field), and a ROS 1 bag (PointCloud2, with the ground truth as a PoseStamped topic);
the ground truth as KITTI and TUM files. Every coordinate stays the same float32. A sequence with
per-point times (velodyne_times/, the simulator's raw frames) gets them as a float32 field
`time` in the binary PCD and `t` in the bag, seconds from the mid-sweep stamp as in the sidecar.

Usage: convert_scans.py KITTI_ROOT SEQ FRAMES OUT
Writes OUT/{bin,pcd_binary,pcd_ascii,ply_binary,ply_ascii}/, OUT/times.txt, OUT/poses.txt,
OUT/poses.tum, OUT/scans.bag and OUT/Tr.yaml (the calibration's Tr as a YAML list).
"""
import decimal
import os
import shutil
import sys

import numpy as np

root, seq, frames, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
src = os.path.join(root, "sequences", seq)
names = sorted(f for f in os.listdir(os.path.join(src, "velodyne")) if f.endswith(".bin"))[:frames]
time_text = open(os.path.join(src, "times.txt")).read().split()[:frames]
pose_lines = open(os.path.join(root, "poses", seq + ".txt")).read().splitlines()[:frames]
for d in ("bin", "pcd_binary", "pcd_ascii", "ply_binary", "ply_ascii"):
    os.makedirs(os.path.join(out, d), exist_ok=True)
with open(os.path.join(out, "times.txt"), "w") as f:
    f.write("\n".join(time_text) + "\n")
with open(os.path.join(out, "poses.txt"), "w") as f:
    f.write("\n".join(pose_lines) + "\n")
for line in open(os.path.join(src, "calib.txt")):
    if line.startswith("Tr:"):
        with open(os.path.join(out, "Tr.yaml"), "w") as f:
            f.write("[" + ", ".join(line.split()[1:]) + "]\n")


def quaternion(R):
    """Shepperd's method: (qx, qy, qz, qw)."""
    t = np.trace(R)
    if t > 0:
        s = 2.0 * np.sqrt(1.0 + t)
        return ((R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s)
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = 0.25 * s
    q[j] = (R[j, i] + R[i, j]) / s
    q[k] = (R[k, i] + R[i, k]) / s
    q[3] = (R[k, j] - R[j, k]) / s
    return tuple(q)


poses = [np.array([float(v) for v in l.split()]).reshape(3, 4) for l in pose_lines]
with open(os.path.join(out, "poses.tum"), "w") as f:
    f.write("# time tx ty tz qx qy qz qw\n")
    for t, P in zip(time_text, poses):
        q = quaternion(P[:, :3])
        f.write("%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n" % ((t,) + tuple(P[:, 3]) + q))

scans = []
for name in names:
    shutil.copy(os.path.join(src, "velodyne", name), os.path.join(out, "bin", name))
    pts = np.fromfile(os.path.join(src, "velodyne", name), dtype=np.float32).reshape(-1, 4)
    sidecar = os.path.join(src, "velodyne_times", name)
    times = np.fromfile(sidecar, dtype=np.float32) if os.path.exists(sidecar) else None
    scans.append((pts, times))
    stem = os.path.splitext(name)[0]
    n = len(pts)
    ring = (np.arange(n) % 64).astype(np.uint16)
    # Binary PCD: intensity first, then y x z, then a uint16 field debias does not read.
    fields = [("intensity", "<f4"), ("y", "<f4"), ("x", "<f4"), ("z", "<f4"), ("ring", "<u2")]
    if times is not None:
        fields.append(("time", "<f4"))
    rec = np.zeros(n, dtype=fields)
    rec["intensity"], rec["y"], rec["x"], rec["z"], rec["ring"] = pts[:, 3], pts[:, 1], pts[:, 0], pts[:, 2], ring
    header = ("FIELDS intensity y x z ring\nSIZE 4 4 4 4 2\nTYPE F F F F U\nCOUNT 1 1 1 1 1\n" if times is None else
              "FIELDS intensity y x z ring time\nSIZE 4 4 4 4 2 4\nTYPE F F F F U F\nCOUNT 1 1 1 1 1 1\n")
    if times is not None:
        rec["time"] = times
    with open(os.path.join(out, "pcd_binary", stem + ".pcd"), "wb") as f:
        f.write(("VERSION 0.7\n%sWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA binary\n"
                 % (header, n, n)).encode())
        f.write(rec.tobytes())
    # '%.9g' prints a float32 so that it reads back as the same float.
    rows = "\n".join("%.9g %.9g %.9g %.9g" % tuple(p) for p in pts.astype(np.float64))
    with open(os.path.join(out, "pcd_ascii", stem + ".pcd"), "w") as f:
        f.write("VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                "WIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA ascii\n%s\n" % (n, n, rows))
    # Binary PLY: reflectance first, then z x y.
    rec = np.zeros(n, dtype=[("reflectance", "<f4"), ("z", "<f4"), ("x", "<f4"), ("y", "<f4")])
    rec["reflectance"], rec["z"], rec["x"], rec["y"] = pts[:, 3], pts[:, 2], pts[:, 0], pts[:, 1]
    with open(os.path.join(out, "ply_binary", stem + ".ply"), "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float reflectance\n"
                 "property float z\nproperty float x\nproperty float y\nend_header\n" % n).encode())
        f.write(rec.tobytes())
    rows = "\n".join("%.9g %.9g %.9g %d %.9g" % (p[0], p[1], p[2], r, p[3]) for p, r in zip(pts.astype(np.float64), ring))
    with open(os.path.join(out, "ply_ascii", stem + ".ply"), "w") as f:
        f.write("ply\nformat ascii 1.0\ncomment converted from KITTI\nelement vertex %d\nproperty float x\n"
                "property float y\nproperty float z\nproperty ushort ring\nproperty float intensity\nend_header\n"
                "%s\n" % (n, rows))

try:
    import genpy
    import rosbag
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import PointCloud2, PointField
except ImportError as e:  # the bag is optional for this script; the test that needs it checks
    print("convert_scans: no bag written (%s)" % e)
    sys.exit(0)


def stamp(text):
    d = decimal.Decimal(text)
    secs = int(d)
    return genpy.Time(secs, int((d - secs) * 1000000000))


# A bag's own (receive) time must be after 0, which rosbag takes for invalid; the header stamps
# carry the frame times.
received = genpy.Duration(1000)
with rosbag.Bag(os.path.join(out, "scans.bag"), "w") as bag:
    for t, (pts, times), P in zip(time_text, scans, poses):
        msg = PointCloud2()
        msg.header.stamp = stamp(t)
        msg.header.frame_id = "velodyne"
        msg.height, msg.width = 1, len(pts)
        names = ("x", "y", "z", "intensity") + (("t",) if times is not None else ())
        msg.fields = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate(names)]
        step = 4 * len(names)
        msg.is_bigendian, msg.point_step, msg.row_step, msg.is_dense = False, step, step * len(pts), True
        msg.data = (pts.tobytes() if times is None else
                    np.hstack([pts, times.reshape(-1, 1)]).astype(np.float32).tobytes())
        bag.write("/velodyne_points", msg, msg.header.stamp + received)
        gt = PoseStamped()
        gt.header.stamp = msg.header.stamp
        gt.pose.position.x, gt.pose.position.y, gt.pose.position.z = P[:, 3]
        q = quaternion(P[:, :3])
        gt.pose.orientation.x, gt.pose.orientation.y, gt.pose.orientation.z, gt.pose.orientation.w = q
        bag.write("/ground_truth", gt, msg.header.stamp + received)
print("convert_scans: %d frames of %s in %s" % (len(names), seq, out))
