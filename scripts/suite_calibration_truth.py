#!/usr/bin/env python3
"""The calibrate stage's learned per-laser errors against the simulator's own, per configuration
of the suite: `debias simulate` writes a sensor unit's truth (sequences/NN/sensor_truth.txt; the
draw depends only on the seed, the laser count and the bias sizes, so one frame of any path
gives it), compared with each fold's /calibrated/laser_errors (the calibration of the other
training drives) in results/suite/<config>/store. Per quarter of the rings (from the bottom):
the correlation of learned and true errors and the rms of their difference over the rms of the
truth (below 1: the correction helps that laser; above 1: it hurts more than no correction).
Markdown on stdout.

Usage: scripts/suite_calibration_truth.py [--debias build/debias] [--variant NAME] jobs/suite/*.yaml
(--variant: the folds of <output>/variants/NAME/store, a variant of scripts/suite.sh)
"""
import argparse
import glob
import os
import subprocess
import tempfile

import h5py
import numpy as np
import yaml

DEFAULT_ELEVATION_DEG, DEFAULT_RANGE = 0.15, 0.015  # sim::CalibrationBias's defaults


def sensor_unit(job):
    sim = job["dataset"]["sim"]
    model = sim.get("sensor", {}).get("model", "hdl64")
    cal = sim.get("biases", {}).get("calibration", {}) or {}
    return (int(sim["seed"]), model, float(cal.get("elevation_sigma_deg", DEFAULT_ELEVATION_DEG)),
            float(cal.get("range_sigma", DEFAULT_RANGE)))


def truth(debias, seed, model):
    """The unit's per-laser errors at the default bias sizes (they scale with the sigmas)."""
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([debias, "simulate", "--path", "straight", "--length", "20", "--frames", "1",
                        "--azimuth-steps", "90", "--sensor", model, "--seed", str(seed), "--biases",
                        "calibration", "--out", out, "--sequence", "00"], check=True, capture_output=True)
        return np.loadtxt(os.path.join(out, "sequences/00/sensor_truth.txt"))


def quarter_stats(true, learned):
    if np.allclose(true, 0):
        return float("nan"), float("nan")
    corr = np.corrcoef(true, learned)[0, 1] if np.std(learned) > 0 else float("nan")
    return corr, np.sqrt(np.mean((true - learned) ** 2)) / np.sqrt(np.mean(true ** 2))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--debias", default="build/debias")
    ap.add_argument("--variant", default="")
    ap.add_argument("jobs", nargs="+")
    a = ap.parse_args()
    print("| configuration | sensor | rings | elevation: corr, rms diff / truth | range: corr, rms diff / truth |")
    print("|---|---|---|---|---|")
    for path in a.jobs:
        job = yaml.safe_load(open(path))
        name = os.path.splitext(os.path.basename(path))[0]
        where = os.path.join(job["output"], "variants", a.variant) if a.variant else job["output"]
        folds = sorted(glob.glob(os.path.join(where, "store", "*", "calibrated.h5")))
        learned = []
        for f in folds:
            g = h5py.File(f, "r")["calibrated"]
            if "inner_drift" in g:  # a fold (not a drive without ground truth's run)
                learned.append(g["laser_errors"][:])
        if not learned:
            continue
        seed, model, el_sigma, r_sigma = sensor_unit(job)
        t = truth(a.debias, seed, model)
        el_true = t[:, 2] * el_sigma / DEFAULT_ELEVATION_DEG
        r_true = t[:, 4] * r_sigma / DEFAULT_RANGE
        n = len(t)
        for q in range(4):
            lo, hi = q * n // 4, (q + 1) * n // 4
            el = [quarter_stats(el_true[lo:hi], e[lo:hi, 0]) for e in learned]
            rg = [quarter_stats(r_true[lo:hi], e[lo:hi, 1]) for e in learned]
            med = lambda v, i: np.nanmedian([x[i] for x in v])
            print(f"| `{name}` | {model} (seed {seed}) | {lo}-{hi - 1} | {med(el, 0):+.2f}, {med(el, 1):.2f} | "
                  f"{med(rg, 0):+.2f}, {med(rg, 1):.2f} |")
    variant = f" --variant {a.variant}" if a.variant else ""
    print(f"\nMedians over each configuration's folds. Written by `scripts/suite_calibration_truth.py{variant} "
          f"jobs/suite/*.yaml`.")


if __name__ == "__main__":
    main()
