#!/usr/bin/env python3
"""The calibrate stage's learned per-laser errors against the simulator's own, per configuration
of the suite: `debias simulate` writes a sensor unit's truth (sequences/NN/sensor_truth.txt; the
draw depends only on the seed, the laser count and the bias sizes, so one frame of any path
gives it), compared with each fold's /calibrated/laser_errors (the calibration of the other
training drives) in results/suite/<config>/store. Per quarter of the rings (from the bottom):
the correlation of learned and true errors and the rms of their difference over the rms of the
truth (below 1: the correction helps that laser; above 1: it hurts more than no correction).
Markdown on stdout.

Usage: scripts/suite_calibration_truth.py [--debias build/debias] [--variant NAME [--compare]] jobs/suite/*.yaml
(--variant: the folds of <output>/variants/NAME/store, a variant of scripts/suite.sh; --compare:
and how many cells it learns closer to the truth than the default run)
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


def learned_errors(job, variant):
    """Each fold's /calibrated/laser_errors of the default run's store or a variant's."""
    where = os.path.join(job["output"], "variants", variant) if variant else job["output"]
    learned = []
    for f in sorted(glob.glob(os.path.join(where, "store", "*", "calibrated.h5"))):
        g = h5py.File(f, "r")["calibrated"]
        if "inner_drift" in g:  # a fold (not a drive without ground truth's run)
            learned.append(g["laser_errors"][:])
    return learned


def quarter_medians(true_el, true_r, learned, q):
    """Per quarter q of the rings: the folds' median (corr, rms ratio) of elevation and of range."""
    n = len(true_el)
    lo, hi = q * n // 4, (q + 1) * n // 4
    el = [quarter_stats(true_el[lo:hi], e[lo:hi, 0]) for e in learned]
    rg = [quarter_stats(true_r[lo:hi], e[lo:hi, 1]) for e in learned]
    med = lambda v, i: float(np.nanmedian([x[i] for x in v]))
    return lo, hi, (med(el, 0), med(el, 1)), (med(rg, 0), med(rg, 1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--debias", default="build/debias")
    ap.add_argument("--variant", default="")
    ap.add_argument("--compare", action="store_true",
                    help="with --variant: also count the cells where it is closer to the truth than the default")
    ap.add_argument("jobs", nargs="+")
    a = ap.parse_args()
    print("| configuration | sensor | rings | elevation: corr, rms diff / truth | range: corr, rms diff / truth |")
    print("|---|---|---|---|---|")
    pairs = []  # (default, variant) rms ratios of elevation and range per cell, for --compare
    for path in a.jobs:
        job = yaml.safe_load(open(path))
        name = os.path.splitext(os.path.basename(path))[0]
        learned = learned_errors(job, a.variant)
        if not learned:
            continue
        seed, model, el_sigma, r_sigma = sensor_unit(job)
        t = truth(a.debias, seed, model)
        el_true = t[:, 2] * el_sigma / DEFAULT_ELEVATION_DEG
        r_true = t[:, 4] * r_sigma / DEFAULT_RANGE
        base = learned_errors(job, "") if a.compare and a.variant else []
        for q in range(4):
            lo, hi, el, rg = quarter_medians(el_true, r_true, learned, q)
            print(f"| `{name}` | {model} (seed {seed}) | {lo}-{hi - 1} | {el[0]:+.2f}, {el[1]:.2f} | "
                  f"{rg[0]:+.2f}, {rg[1]:.2f} |")
            if base and np.any(el_true[lo:hi]):
                _, _, bel, brg = quarter_medians(el_true, r_true, base, q)
                if not (np.isnan(bel[0]) and np.isnan(el[0])):  # rings neither run learned (min_range)
                    pairs.append((bel[1], el[1], brg[1], rg[1]))
    variant = f" --variant {a.variant}" if a.variant else ""
    print(f"\nMedians over each configuration's folds. Written by `scripts/suite_calibration_truth.py{variant}"
          f"{' --compare' if a.compare else ''} jobs/suite/*.yaml`.")
    if pairs:
        p = np.array(pairs)
        print(f"\nAgainst the default's calibration, over the {len(p)} cells (configuration, quarter of the rings) where either learned: "
              f"`{a.variant}` is closer to the truth in elevation in {int((p[:, 1] < p[:, 0]).sum())} "
              f"(median rms ratio {np.median(p[:, 0]):.2f} -> {np.median(p[:, 1]):.2f}), in range in "
              f"{int((p[:, 3] < p[:, 2]).sum())} ({np.median(p[:, 2]):.2f} -> {np.median(p[:, 3]):.2f}).")


if __name__ == "__main__":
    main()
