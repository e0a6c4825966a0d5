#!/usr/bin/env python3
"""Compare simulated KITTI-layout scans with the real KITTI snippets, write a markdown report.

usage: sim_vs_real.py SIM_ROOT REAL_ROOT OUT.md [--sequences 00 01 ...] [--note TEXT]
Both roots are KITTI layouts (sequences/NN/velodyne/*.bin). Statistics per side, pooled over
all frames of the given sequences: points per frame, range and reflectance histograms, fraction
of ground points (z below -1.73 m + 0.3 m in the sensor frame, i.e. within 0.3 m of the road).
"""
import argparse
import glob
import os

import numpy as np

import sim_vs_real_features

RANGE_BINS = [0, 5, 10, 20, 40, 80, 1e9]
REFL_BINS = [0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.6, 1.01]
GROUND_Z = -1.73 + 0.3


def load(root, seq):
    files = sorted(glob.glob(os.path.join(root, "sequences", seq, "velodyne", "*.bin")))
    return [np.fromfile(f, dtype=np.float32).reshape(-1, 4) for f in files]


def stats(scans):
    pts = np.concatenate(scans)
    r = np.linalg.norm(pts[:, :3], axis=1)
    return {
        "frames": len(scans),
        "points": np.mean([len(s) for s in scans]),
        "range_hist": np.histogram(r, RANGE_BINS)[0] / len(r),
        "refl_hist": np.histogram(np.clip(pts[:, 3], 0, 1), REFL_BINS)[0] / len(r),
        "range_median": float(np.median(r)),
        "refl_median": float(np.median(pts[:, 3])),
        "refl_zero": float(np.mean(pts[:, 3] <= 0.0)),
        "ground": float(np.mean(pts[:, 2] < GROUND_Z)),
        "z_p5": float(np.percentile(pts[:, 2], 5)),
    }


def label(bins, i, unit=""):
    hi = bins[i + 1]
    return f"{bins[i]:g}-{hi:g}{unit}" if hi < 1e8 else f">{bins[i]:g}{unit}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sim_root")
    ap.add_argument("real_root")
    ap.add_argument("out")
    ap.add_argument("--sequences", nargs="+", default=["00", "01", "02", "03", "04", "05"])
    ap.add_argument("--note", default="")
    ap.add_argument("--real-store", help="store of `debias extract` on REAL_ROOT: adds keypoints and features")
    ap.add_argument("--sim-store", help="store of `debias extract` on SIM_ROOT")
    ap.add_argument("--long-store", help="store of a long simulated drive, for reference (e.g. results/sim-kitti-short/store)")
    a = ap.parse_args()
    rows, sim_all, real_all = [], [], []
    for seq in a.sequences:
        s, r = load(a.sim_root, seq), load(a.real_root, seq)
        if not s or not r:
            continue
        sim_all += s
        real_all += r
        S, R = stats(s), stats(r)
        rows.append((seq, S, R))
    S, R = stats(sim_all), stats(real_all)
    L = ["# Simulated vs real KITTI scans", ""]
    if a.note:
        L += [a.note, ""]
    L += ["Real: `../shared/data/kitti-snippets` (first 10 frames of 00..05, HDL-64E, motion-compensated).",
          "Sim: `debias simulate` along the same ground-truth poses (same frames), written by",
          "`scripts/sim_vs_real.sh`. Ground = points with z < -1.43 m in the sensor frame.", "",
          "## Per sequence", "",
          "| seq | points/frame sim | real | median range sim [m] | real | median refl sim | real | ground frac sim | real |",
          "|---|---|---|---|---|---|---|---|---|"]
    for seq, s, r in rows:
        L.append(f"| {seq} | {s['points']:.0f} | {r['points']:.0f} | {s['range_median']:.1f} | {r['range_median']:.1f} | "
                 f"{s['refl_median']:.2f} | {r['refl_median']:.2f} | {s['ground']:.3f} | {r['ground']:.3f} |")
    L += ["", "## Range histogram (fraction of points, all sequences)", "", "| range | sim | real |", "|---|---|---|"]
    for i in range(len(RANGE_BINS) - 1):
        L.append(f"| {label(RANGE_BINS, i, ' m')} | {S['range_hist'][i]:.3f} | {R['range_hist'][i]:.3f} |")
    L += ["", "## Reflectance histogram (fraction of points, all sequences)", "", "| reflectance | sim | real |", "|---|---|---|"]
    for i in range(len(REFL_BINS) - 1):
        L.append(f"| {label(REFL_BINS, i)} | {S['refl_hist'][i]:.3f} | {R['refl_hist'][i]:.3f} |")
    L += ["", "## Summary", "", "| statistic | sim | real |", "|---|---|---|",
          f"| frames | {S['frames']} | {R['frames']} |",
          f"| points per frame | {S['points']:.0f} | {R['points']:.0f} |",
          f"| median range [m] | {S['range_median']:.1f} | {R['range_median']:.1f} |",
          f"| median reflectance | {S['refl_median']:.2f} | {R['refl_median']:.2f} |",
          f"| reflectance exactly 0 | {S['refl_zero']:.3f} | {R['refl_zero']:.3f} |",
          f"| ground fraction | {S['ground']:.3f} | {R['ground']:.3f} |",
          f"| 5th percentile of z [m] | {S['z_p5']:.2f} | {R['z_p5']:.2f} |"]
    if a.real_store and a.sim_store:
        L += sim_vs_real_features.section(a.real_store, a.sim_store, a.sequences, a.long_store)
    L.append("")
    with open(a.out, "w") as f:
        f.write("\n".join(L))
    print("\n".join(L))


if __name__ == "__main__":
    main()
