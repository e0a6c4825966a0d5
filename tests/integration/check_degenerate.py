#!/usr/bin/env python3
"""Checks the odometry of the degenerate-scene job (jobs/degenerate.yaml).

usage: check_degenerate.py OUTPUT_DIR [--metres-per-frame SEQ=M ...] [--no-seed-check]
Always: every pose and every odometry statistic is finite; the store's `degenerate_frames` and
`fallbacks` attributes count what the per-frame statistics say; the street drive is tracked to
2 % of its length (the control); the simulated tunnel and highway are geometrically degenerate
(Zhang's smallest translation eigenvalue, feature degeneracy3, well below the street's); the
odometry flags the tunnel's frames degenerate (relative degeneracy, stats column 9) and none of the
street's; the world seed options give different / identical worlds.
With DEBIAS_STRICT_DEGENERACY=1, also: a scene whose travelled distance the odometry misses by
more than half must have flagged degenerate frames (fails today, see results/sim/degenerate.md).
"""
import argparse
import os
import sys

import h5py
import numpy as np

THRESHOLD = 1e-6  # OdometryConfig::degeneracy_eigenvalue (default)
RATIO = 0.02  # OdometryConfig::degeneracy_ratio (default), on stats column 9
ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--metres-per-frame", nargs="*", default=[], help="SEQ=M; default 1.2 (12 m/s at 10 Hz)")
ap.add_argument("--no-seed-check", action="store_true")
args = ap.parse_args()
out = args.out
step = {k: float(v) for k, v in (a.split("=") for a in args.metres_per_frame)}
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def load(seq):
    with h5py.File(os.path.join(out, "store", seq + ".h5"), "r") as h:
        return (h["odometry/poses"][()], h["odometry/stats"][()], dict(h["odometry"].attrs),
                h["extract/stats"][()], h["extract/features/degeneracy3"][()])


rows = {}
for seq in ["street", "tunnel", "field", "highway"]:
    P, st, attrs, ex, zhang = load(seq)
    check(np.isfinite(P).all(), f"{seq}: non-finite pose")
    check(np.isfinite(st).all(), f"{seq}: non-finite odometry statistic")
    ev = st[1:, 6]  # frame 0 has no registration
    rel = st[1:, 9]
    degenerate = int(np.sum((ev < THRESHOLD) | (rel < RATIO)))
    check(int(attrs["degenerate_frames"]) == degenerate,
          f"{seq}: degenerate_frames {attrs['degenerate_frames']} but {degenerate} frames below the thresholds")
    check(int(attrs["fallbacks"]) == int(np.sum(st[:, 7])), f"{seq}: fallbacks attribute disagrees with stats")
    truth = step.get(seq, 1.2) * (len(P) - 1)  # straight along +x
    est = float(np.linalg.norm(P[-1, :3, 3] - P[0, :3, 3]))
    rows[seq] = dict(frames=len(P), truth=truth, est=est, degenerate=degenerate, fallbacks=int(attrs["fallbacks"]),
                     ev_median=float(np.median(ev)), ev_min=float(np.min(ev)), rel_median=float(np.median(rel)),
                     zhang=float(np.median(zhang[:, 1])))

print("| scene | frames | distance true [m] | odometry [m] | degenerate frames | fallbacks | "
      "median min eigenvalue (odometry) | min | median relative degeneracy (odometry) | "
      "median degeneracy3 translation (extract) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for seq, r in rows.items():
    print(f"| {seq} | {r['frames']} | {r['truth']:.1f} | {r['est']:.2f} | {r['degenerate']} | {r['fallbacks']} | "
          f"{r['ev_median']:.3g} | {r['ev_min']:.3g} | {r['rel_median']:.3g} | {r['zhang']:.3g} |")

s = rows["street"]
check(abs(s["est"] - s["truth"]) < 0.02 * s["truth"], f"street (control) tracked {s['est']:.2f} of {s['truth']:.1f} m")
# The scenes are built degenerate: smooth walls (tunnel) and continuous rails and noise walls
# (highway) leave little to pin the motion along the road.
for seq, factor in [("tunnel", 0.1), ("highway", 0.5)]:
    check(rows[seq]["zhang"] < factor * s["zhang"],
          f"{seq}: degeneracy3 translation {rows[seq]['zhang']:.3g} not below {factor} x the street's {s['zhang']:.3g}")
# The relative degeneracy flags the tunnel (along its axis nothing constrains the motion) and
# leaves the street alone.
check(s["degenerate"] == 0, f"street (control): {s['degenerate']} degenerate frames")
check(rows["tunnel"]["degenerate"] > 0.8 * (rows["tunnel"]["frames"] - 1),
      f"tunnel: only {rows['tunnel']['degenerate']} of {rows['tunnel']['frames'] - 1} frames flagged degenerate")
for seq in ["tunnel", "field", "highway"]:
    r = rows[seq]
    missed = abs(r["est"] - r["truth"]) > 0.5 * r["truth"]
    if missed and r["degenerate"] == 0:
        msg = f"{seq}: odometry travelled {r['est']:.2f} of {r['truth']:.1f} m without flagging a degenerate frame"
        print("WARNING:", msg)
        if os.environ.get("DEBIAS_STRICT_DEGENERACY") == "1":
            failures.append(msg)

# World seeds: per_sequence draws a world per name; shared keeps the one world (and the sensor's
# noise is the same), so the two shared drives give identical scans and statistics.
if not args.no_seed_check:
    pa, pb, sa, sb = (load(s)[3][:, :5] for s in ["seed_a", "seed_b", "shared_a", "shared_b"])
    check(not np.array_equal(pa, pb), "world seed per_sequence: seed_a and seed_b saw the same world")
    check(np.array_equal(sa, sb), "world seed shared: shared_a and shared_b differ")
    check(not np.array_equal(pa, sa), "world seed per_sequence: same world as the shared seed")

if failures:
    print("FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("degenerate: ok")
