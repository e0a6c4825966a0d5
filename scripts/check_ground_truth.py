#!/usr/bin/env python3
"""Finds stretches of a KITTI ground truth that repeat one relative motion: a constant-velocity
fill rather than a measurement.

A measured trajectory (GPS/INS) changes its frame-to-frame motion by a median 0.08-0.18 degree
from one frame to the next (KITTI 00..10); a moving stretch whose relative motions all agree to
0.02 degree and 5 mm (the poses are printed to 7 digits: ~0.005 degree) is extrapolated. Evaluating odometry there scores it against the fill. KITTI sequence 00
repeats one motion for its first 14 frames (all of kitti-snippets/00), while the scans show the car
accelerating (our odometry and PCL's GICP agree: 0.68 -> 0.82 m a frame against a constant 0.86 m;
bench/odometry_kitti.cpp, results/odometry/summary.md).

Usage: scripts/check_ground_truth.py [poses.txt ...]   (default: ../shared/data/kitti-gt/poses/*.txt)
Prints, per file, the longest such stretch and every one of at least --min-frames frames.
"""
import argparse
import glob
import os
import sys

import numpy as np


def relative_motions(path):
    rows = np.loadtxt(path, ndmin=2)
    if rows.shape[1] != 12:
        sys.exit(f"{path}: expected 12 numbers a line, found {rows.shape[1]}")
    T = np.tile(np.eye(4), (len(rows), 1, 1))
    T[:, :3, :] = rows.reshape(-1, 3, 4)
    rel = np.linalg.inv(T[:-1]) @ T[1:]
    return rel


def rotation_angle_deg(R):
    # atan2 of sine and cosine: arccos of the trace alone loses small angles to rounding.
    c = (np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0
    w = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], axis=-1)
    return np.degrees(np.arctan2(np.linalg.norm(w, axis=-1) / 2.0, c))


def repeated_stretches(rel, max_rot_deg, max_trans_m, min_step_m):
    """Runs of frames k..m whose relative motions rel[k-1..m-1] differ from their predecessor by
    less than the thresholds while moving (a standing car repeats the identity, rightly).
    Returns (first_frame, last_frame) pairs of the poses covered."""
    d_rot = rotation_angle_deg(np.swapaxes(rel[:-1, :3, :3], 1, 2) @ rel[1:, :3, :3])
    d_trans = np.linalg.norm(rel[1:, :3, 3] - rel[:-1, :3, 3], axis=1)
    moving = np.linalg.norm(rel[1:, :3, 3], axis=1) > min_step_m
    same = (d_rot < max_rot_deg) & (d_trans < max_trans_m) & moving
    # same[i]: rel[i] ~ rel[i + 1]. A run same[a .. b - 1] makes rel[a .. b] alike: poses a .. b + 1.
    runs, start = [], None
    for i, s in enumerate(same):
        if s and start is None:
            start = i
        if not s and start is not None:
            runs.append((start, i + 1))
            start = None
    if start is not None:
        runs.append((start, len(same) + 1))
    return runs


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default = sorted(glob.glob(os.path.join(here, "..", "..", "shared", "data", "kitti-gt", "poses", "*.txt")))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("poses", nargs="*", default=default)
    ap.add_argument("--max-rot-deg", type=float, default=0.02)
    ap.add_argument("--max-trans-m", type=float, default=5e-3)
    ap.add_argument("--min-frames", type=int, default=5)
    ap.add_argument("--min-step-m", type=float, default=0.05, help="slower frames count as standing")
    args = ap.parse_args()
    if not args.poses:
        sys.exit("no pose files given and none found under ../shared/data/kitti-gt/poses")
    print(f"relative motion repeated to {args.max_rot_deg:g} deg and {args.max_trans_m * 1000:g} mm "
          f"while moving (stretches of >= {args.min_frames} frames)")
    for path in args.poses:
        rel = relative_motions(path)
        d_rot = rotation_angle_deg(np.swapaxes(rel[:-1, :3, :3], 1, 2) @ rel[1:, :3, :3])
        runs = repeated_stretches(rel, args.max_rot_deg, args.max_trans_m, args.min_step_m)
        long_runs = [r for r in runs if r[1] - r[0] + 1 >= args.min_frames]
        longest = max((r[1] - r[0] + 1 for r in runs), default=0)
        text = ", ".join(f"frames {a}..{b}" for a, b in long_runs) or "none"
        print(f"{os.path.relpath(path)}: {len(rel) + 1} poses, median change of the relative rotation "
              f"{np.median(d_rot):.4f} deg a frame; longest repeated stretch {longest} frames; {text}")


if __name__ == "__main__":
    main()
