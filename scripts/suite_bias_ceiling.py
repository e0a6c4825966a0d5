#!/usr/bin/env python3
"""How much of the oracle's gain can a correction learned from other sequences reach at all?

A measurement for issue #16, on the stores scripts/suite.sh wrote. The oracle corrections of
`debias diagnose` feed Algorithm 1 with each sequence's own errors: they remove the odometry's
random walk as well as its bias. A correction learned on other sequences can at best know the
population's bias. Per configuration this script applies, with Algorithm 1 and the devkit metric
(both re-implemented here and checked against the diagnosis' uncorrected and other-sequences'
rows):

  others    the other sequences' mean window error (what a GP without informative inputs gives)
  population the mean window error of all sequences of the configuration, held-out one included:
            the bias a perfect cross-sequence learner would know (a ceiling, not a method)
  own       each sequence's own mean error (diagnose's oracle constant)
  ... per metre  the same errors as a rate per metre the odometry moved (sum of the window errors
            over the sum of the window lengths), applied to each window times its own length
            (what `stages.cv.constant: per_metre` predicts)
  oracle    each sequence's own window errors (diagnose's oracle z, roll, pitch)

for the DOF sets z/roll/pitch and pitch alone, with the share of the total gain of `oracle` each
reaches and the worst sequence's relative change. Then the frontier over the whole suite: the
population's bias applied at a fraction of its size (the shrinkage a selection may choose), the
mean share of the oracle's gain it captures against how many configurations it leaves with a
sequence made worse by more than 10 %, per window and per metre. It also asks whether the spread of the
sequences' mean errors is more than the odometry's own frame-to-frame noise makes: per DOF, the
spread the sequence means would have if the window errors were the overlapping sums of white
per-frame noise (long-run variance from the autocovariances at lags below kappa), against the
observed spread.

Usage: scripts/suite_bias_ceiling.py [--out results/suite/bias-ceiling.md] jobs/suite/*.yaml
"""
import argparse
import os
import sys

import h5py
import numpy as np
import yaml

DOF_NAMES = ["x", "y", "z", "roll", "pitch", "yaw"]
LENGTHS = [100, 200, 300, 400, 500, 600, 700, 800]
KITTI00_TR = np.array([[4.276802385584e-04, -9.999672484946e-01, -8.084491683471e-03, -1.198459927713e-02],
               [-7.210626507497e-03, 8.081198471645e-03, -9.999413164504e-01, -5.403984729748e-02],
               [9.999738645903e-01, 4.859485810390e-04, -7.206933692422e-03, -2.921968648686e-01],
               [0, 0, 0, 1]])  # sim::kitti00_Tr(), the simulator's calibration without a calib.txt


def read_tr(poses_path):
    """Tr of the calib.txt beside a KITTI pose file, as sim::load_kitti_trajectory finds it."""
    seq_dir = os.path.join(os.path.dirname(os.path.dirname(poses_path)), "sequences",
                           os.path.splitext(os.path.basename(poses_path))[0])
    path = os.path.join(seq_dir, "calib.txt")
    if not os.path.exists(path):
        return KITTI00_TR
    with open(path) as f:
        for line in f:
            if line.startswith("Tr:"):
                return np.vstack([np.array(line.split()[1:], float).reshape(3, 4), [0, 0, 0, 1]])
    return KITTI00_TR


def hat(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def se3_exp(xi):
    """exp of [rho; phi] (DESIGN.md's order), as geometry::se3_exp."""
    rho, phi = xi[:3], xi[3:]
    th = np.linalg.norm(phi)
    K = hat(phi)
    if th < 1e-10:
        R = np.eye(3) + K
        V = np.eye(3) + 0.5 * K
    else:
        R = np.eye(3) + np.sin(th) / th * K + (1 - np.cos(th)) / th**2 * K @ K
        V = np.eye(3) + (1 - np.cos(th)) / th**2 * K + (th - np.sin(th)) / th**3 * K @ K
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, V @ rho
    return T


def apply_correction(odom, xi_star, kappa):
    out = odom.copy()
    for tau in range(kappa, len(odom)):
        step = np.linalg.inv(odom[tau - 1]) @ odom[tau]
        out[tau] = out[tau - 1] @ step @ se3_exp(-xi_star[tau - kappa] / kappa)
    return out


def segment_errors(gt, res):
    """The devkit's (t_err, length) per segment, poses in the camera frame."""
    d = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(gt[:, :3, 3], axis=0), axis=1))])
    out = []
    for a in range(0, len(gt), 10):
        for length in LENGTHS:
            b = np.searchsorted(d, d[a] + length)
            if b >= len(gt):
                continue
            E = np.linalg.inv(np.linalg.inv(res[a]) @ res[b]) @ (np.linalg.inv(gt[a]) @ gt[b])
            out.append(np.linalg.norm(E[:3, 3]) / length)
    return out


def to_camera(traj, Tr):
    Ti = np.linalg.inv(Tr)
    return np.array([Tr @ T @ Ti for T in traj])


def load(job_path):
    with open(job_path) as f:
        job = yaml.safe_load(f)
    out_dir = job["output"]  # relative to the repository root, where this runs
    kappa = int(job.get("kappa", 10))
    seqs = []
    for s in job["dataset"]["sim"]["sequences"]:
        name = s["name"]
        with h5py.File(os.path.join(out_dir, "store", name + ".h5"), "r") as f:
            odom = f["odometry/poses"][()]
            xi = f["errors/xi"][()]
        gt = np.loadtxt(os.path.join(out_dir, "poses", "ground_truth", name + ".txt")).reshape(-1, 3, 4)
        gt = np.concatenate([gt, np.tile([[[0, 0, 0, 1]]], (len(gt), 1, 1))], axis=1)
        # A synthetic path (`path:` instead of `poses:`) uses the simulator's KITTI 00 calibration.
        tr = (read_tr(os.path.normpath(os.path.join(os.path.dirname(job_path), "..", "..", s["poses"])))
              if "poses" in s else KITTI00_TR)
        # |t| of T_odom(tau, tau-kappa): the window's length, as pipeline::window_lengths.
        length = np.linalg.norm(odom[kappa:, :3, 3] - odom[:-kappa, :3, 3], axis=1)
        seqs.append({"name": name, "odom": odom, "xi": xi, "gt_cam": gt[: len(odom)], "Tr": tr,
                     "length": length})
    return job, kappa, seqs


def drift(seqs, rows, kappa):
    """Pooled t_err (%) and per-sequence t_err after Algorithm 1 with rows[s] (None = uncorrected)."""
    pooled, per = [], []
    for q, r in zip(seqs, rows):
        traj = q["odom"] if r is None else apply_correction(q["odom"], r, kappa)
        e = segment_errors(q["gt_cam"], to_camera(traj, q["Tr"]))
        pooled += e
        per.append(100 * np.mean(e) if e else np.nan)
    return 100 * np.mean(pooled), np.array(per)


def noise_spread(seqs, kappa):
    """Per DOF: observed sd of the sequence means, and the sd white per-frame noise would give."""
    means = np.array([q["xi"].mean(0) for q in seqs])
    observed = means.std(0)
    predicted = []
    for q in seqs:
        x = q["xi"] - q["xi"].mean(0)
        n = len(x)
        lrv = (x * x).mean(0)
        for h in range(1, kappa):
            lrv = lrv + 2 * (x[h:] * x[:-h]).sum(0) / n
        predicted.append(np.maximum(lrv, 0) / n)
    return observed, np.sqrt(np.mean(predicted, axis=0))


def best_within(frontier, dofs_name, model, harm=0.1):
    """Per configuration, the capture of the largest fraction whose worst sequence is within harm."""
    per_scale = sorted((sc, v) for (d, m, sc), v in frontier.items() if d == dofs_name and m == model)
    best = [0.0] * len(per_scale[0][1])
    for _, v in per_scale:
        for i, (capture, worst) in enumerate(v):
            if worst <= harm:
                best[i] = max(best[i], capture)
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="results/suite/bias-ceiling.md")
    ap.add_argument("jobs", nargs="+")
    a = ap.parse_args()
    rows_md, noise_md = [], []
    scales = [0.125, 0.25, 0.5, 0.75, 1.0]
    frontier = {}
    for job_path in a.jobs:
        job, kappa, seqs = load(job_path)
        cfg = os.path.splitext(os.path.basename(job_path))[0]
        all_xi = np.vstack([q["xi"] for q in seqs])
        population = all_xi.mean(0)
        population_rate = all_xi.sum(0) / sum(q["length"].sum() for q in seqs)

        def constant(value_of, mask):
            return [np.tile(np.where(mask, value_of(i), 0.0), (len(q["xi"]), 1)) for i, q in enumerate(seqs)]

        def others(i):
            return np.vstack([q["xi"] for j, q in enumerate(seqs) if j != i]).mean(0)

        def per_metre(rate_of, mask):
            return [np.where(mask, rate_of(i), 0.0)[None, :] * q["length"][:, None] for i, q in enumerate(seqs)]

        def others_rate(i):
            rest = [q for j, q in enumerate(seqs) if j != i]
            return sum(q["xi"].sum(0) for q in rest) / sum(q["length"].sum() for q in rest)

        base, base_per = drift(seqs, [None] * len(seqs), kappa)
        results = {}
        for dofs_name, dofs in [("z/roll/pitch", [2, 3, 4]), ("pitch", [4])]:
            mask = np.isin(np.arange(6), dofs)
            variants = {
                "others": constant(others, mask),
                "population": constant(lambda i: population, mask),
                "own": constant(lambda i: seqs[i]["xi"].mean(0), mask),
                "others per metre": per_metre(others_rate, mask),
                "population per metre": per_metre(lambda i: population_rate, mask),
                "oracle": [np.where(mask, q["xi"], 0.0) for q in seqs],
            }
            for v, rows in variants.items():
                t, per = drift(seqs, rows, kappa)
                results[(dofs_name, v)] = (t, np.nanmax(per / base_per - 1))
        oracle_gain = base - results[("z/roll/pitch", "oracle")][0]
        for dofs_name, dofs in [("z/roll/pitch", [2, 3, 4]), ("pitch", [4])]:
            mask = np.isin(np.arange(6), dofs)
            for scale in scales:
                for model, rows in [("per window", constant(lambda i: scale * population, mask)),
                                    ("per metre", per_metre(lambda i: scale * population_rate, mask))]:
                    t, per = drift(seqs, rows, kappa)
                    frontier.setdefault((dofs_name, model, scale), []).append(((base - t) / oracle_gain,
                                                                               np.nanmax(per / base_per - 1)))
        cells = []
        for key in [("z/roll/pitch", "others"), ("z/roll/pitch", "population"), ("z/roll/pitch", "others per metre"),
                    ("z/roll/pitch", "population per metre"), ("pitch", "others"), ("pitch", "population"),
                    ("z/roll/pitch", "own"), ("z/roll/pitch", "oracle")]:
            t, worst = results[key]
            cells.append(f"{100 * (t / base - 1):+.1f} % ({100 * (base - t) / oracle_gain:.0f} %; worst {100 * worst:+.0f} %)")
        rows_md.append(f"| `{cfg}` | {len(seqs)} | {base:.4f} % | " + " | ".join(cells) + " |")
        obs, pred = noise_spread(seqs, kappa)
        noise_md.append(f"| `{cfg}` | " + " | ".join(f"{obs[d]:.2e} / {pred[d]:.2e} ({(pred[d] / obs[d])**2:.2f})"
                                                        for d in [2, 3, 4]) + " |")
        print(rows_md[-1], file=sys.stderr)
        print(noise_md[-1], file=sys.stderr)
    md = ["# How much of the oracle a correction learned on other sequences can reach (issue #16)", "",
          "Written by `scripts/suite_bias_ceiling.py " + " ".join(a.jobs) + "` from the suite's stores.",
          "Each cell: the total drift change relative to the uncorrected odometry, the share of the oracle",
          "z/roll/pitch gain it reaches, and the worst sequence's relative change. `population` is a ceiling,",
          "not a method: it knows the mean error of all sequences of the configuration, the held-out one",
          "included.", "",
          "| configuration | seqs | uncorrected | others' constant z/roll/pitch | population z/roll/pitch |"
          " others' per metre z/roll/pitch | population per metre z/roll/pitch |"
          " others' constant pitch | population pitch | own constant z/roll/pitch | oracle z/roll/pitch |",
          "|---|---|---|---|---|---|---|---|---|---|---|"] + rows_md + [
          "", "## The frontier: the population's bias, shrunk", "",
          "Over the configurations above: the population's bias (its mean error per window, or its rate",
          "per metre times each window's length) applied at a fraction of its size, the mean share of the",
          "oracle z/roll/pitch gain it captures, and how many configurations then have a sequence made",
          "worse by more than 10 % (issue #16's per-sequence check).", "",
          "| DOF | bias | fraction | captured of the oracle (mean) | configurations failing the 10 % check | worst sequence |",
          "|---|---|---|---|---|---|"] + [
          f"| {d} | {m} | {s} | {100 * np.mean([c for c, _ in v]):.0f} % | {sum(w > 0.1 for _, w in v)} of {len(v)} |"
          f" {100 * max(w for _, w in v):+.0f} % |" for (d, m, s), v in sorted(frontier.items())] + [
          f"| {d} | {m} | per configuration the largest within the check (an oracle selection) | "
          f"{100 * np.mean(best_within(frontier, d, m)):.0f} % | 0 of {len(rows_md)} | |"
          for d in ["z/roll/pitch", "pitch"] for m in ["per window", "per metre"]] + [
          "", "## Is the spread of the sequences' mean errors more than the odometry's own noise?", "",
          "Per DOF: the observed standard deviation of the sequences' mean window errors / the one the",
          "window errors' own frame-to-frame noise predicts (overlapping windows of white per-frame",
          "noise), and in brackets their variance ratio, predicted / observed: near or above 1 the spread",
          "is the odometry's own random walk, which no input can predict; well below 1 the sequences' bias",
          "really differs, and inputs that describe why could learn it.", "",
          "| configuration | z | roll | pitch |", "|---|---|---|---|"] + noise_md
    with open(a.out, "w") as f:
        f.write("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
