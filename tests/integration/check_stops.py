#!/usr/bin/env python3
"""Per-frame motion error of the odometry against the ground truth (KITTI camera-frame pose files):
prints the worst frames and exits 1 when any frame's translation or rotation error exceeds the bounds.
Usage: check_stops.py OUTPUT SEQUENCE MAX_CM MAX_DEG [--expect-failure] [--frames FIRST-LAST]
(--frames: only those frames' motions, e.g. a stop of a longer drive)"""
import sys

import numpy as np


def load(path):
    a = np.loadtxt(path)
    T = np.tile(np.eye(4), (len(a), 1, 1))
    T[:, :3, :] = a.reshape(-1, 3, 4)
    return T


out, seq, max_cm, max_deg = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
expect_failure = "--expect-failure" in sys.argv
first, last = 1, None
if "--frames" in sys.argv:
    first, last = (int(v) for v in sys.argv[sys.argv.index("--frames") + 1].split("-"))
gt, odo = load(f"{out}/poses/ground_truth/{seq}.txt"), load(f"{out}/poses/odometry/{seq}.txt")
assert len(gt) == len(odo), f"{len(gt)} ground-truth poses, {len(odo)} odometry poses"
rows = []
for k in range(max(first, 1), len(gt) if last is None else min(last + 1, len(gt))):
    e = np.linalg.inv(np.linalg.inv(gt[k - 1]) @ gt[k]) @ (np.linalg.inv(odo[k - 1]) @ odo[k])
    cm = 100 * np.linalg.norm(e[:3, 3])
    deg = np.degrees(np.arccos(np.clip((np.trace(e[:3, :3]) - 1) / 2, -1, 1)))
    speed = 100 * np.linalg.norm((np.linalg.inv(gt[k - 1]) @ gt[k])[:3, 3])
    rows.append((k, speed, cm, deg))
worst_cm, worst_deg = max(rows, key=lambda r: r[2]), max(rows, key=lambda r: r[3])
print(f"{len(gt)} frames; worst translation: frame {worst_cm[0]} ({worst_cm[1]:.1f} cm/frame true) off by "
      f"{worst_cm[2]:.2f} cm; worst rotation: frame {worst_deg[0]} off by {worst_deg[3]:.3f} deg")
bad = [r for r in rows if r[2] > max_cm or r[3] > max_deg]
if expect_failure:
    if not bad:
        print("expected frames beyond the bounds (the test could not fail)")
        sys.exit(1)
    print(f"{len(bad)} frames beyond {max_cm} cm / {max_deg} deg, as expected")
    sys.exit(0)
for k, speed, cm, deg in bad[:20]:
    print(f"frame {k}: true motion {speed:.1f} cm, error {cm:.2f} cm, {deg:.3f} deg")
sys.exit(1 if bad else 0)
