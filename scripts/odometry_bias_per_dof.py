#!/usr/bin/env python3
"""The odometry's systematic error per degree of freedom: the mean frame-to-frame motion error
against the ground truth, in the KITTI camera frame of the run's poses/ (x right, y down,
z forward: a rotation about x is the pitch), and the end point's error in the last true frame.

A bias that repeats every frame (a sensor error seen the same way on every scan) shows as a mean
far from zero in one degree of freedom; the ideal sensor's means are near zero.

  scripts/odometry_bias_per_dof.py RUN_DIR [RUN_DIR ...]     # RUN_DIR holds poses/{odometry,ground_truth}
  scripts/odometry_bias_per_dof.py --estimate corrected RUN_DIR ...   # poses/corrected instead
"""
import pathlib
import sys

import numpy as np


def load(path):
    rows = np.loadtxt(path).reshape(-1, 3, 4)
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    poses[:, :3, :] = rows
    return poses


def per_frame_errors(truth, estimate):
    errors = []
    for k in range(len(truth) - 1):
        step_true = np.linalg.inv(truth[k]) @ truth[k + 1]
        step_est = np.linalg.inv(estimate[k]) @ estimate[k + 1]
        e = np.linalg.inv(step_true) @ step_est
        r = e[:3, :3]
        rotation = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2.0
        errors.append(np.r_[e[:3, 3], rotation])
    return np.array(errors)


def main(runs, estimate):
    print(f"| run | sequence ({estimate}) | mean step error x / y / z (mm) | pitch / yaw / roll (mdeg) | end error x / y / z (m) |")
    print("|---|---|---|---|---|")
    for run in map(pathlib.Path, runs):
        for odometry in sorted((run / "poses" / estimate).glob("*.txt")):
            truth_path = run / "poses" / "ground_truth" / odometry.name
            if not truth_path.exists():
                continue
            truth, estimated = load(truth_path), load(odometry)
            n = min(len(truth), len(estimated))
            mean = per_frame_errors(truth[:n], estimated[:n]).mean(axis=0)
            end = (np.linalg.inv(truth[n - 1]) @ estimated[n - 1])[:3, 3]
            t = " / ".join(f"{v * 1e3:+.2f}" for v in mean[:3])
            rot = " / ".join(f"{np.degrees(v) * 1e3:+.2f}" for v in mean[3:])
            e = " / ".join(f"{v:+.2f}" for v in end)
            print(f"| {run} | {odometry.stem} | {t} | {rot} | {e} |")


if __name__ == "__main__":
    args = sys.argv[1:]
    which = "odometry"
    if args[:1] == ["--estimate"]:
        which, args = args[1], args[2:]
    if not args:
        sys.exit(__doc__)
    main(args, which)
