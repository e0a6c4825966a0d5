#!/usr/bin/env python3
"""Do inputs from scene physics predict the slow window error of a sequence nobody trained on?

A probe for issue #16 item 4, run on the stores scripts/suite.sh made (old single-file layout:
<output>/store/<seq>.h5 with extract/, odometry/, errors/ groups). Per configuration and DOF
(z, roll, pitch), leave-one-sequence-out: ridge regression of the kappa-window error on window
inputs low-passed over 101 frames (the part of the error that drifts), its penalty chosen by an
inner leave-one-sequence-out over the training sequences alone (nested, like the cv stage). Score:
the share of the held-out sequence's low-passed error energy removed, 1 - |slow - pred|^2 / |slow|^2
(1 = all of it, 0 = none, < 0 = worse than no correction), averaged over the held-out sequences.

Input sets:
  constant  the training sequences' mean error (no inputs)
  stored    every feature set the extract stage stores (normals3, azimuth16, ... 63 columns) and the
            odometry's velocity6
  physics   per frame, for ground and for other planar keypoints: their share, range mean and
            spread, mean |cos incidence|, mean height, fore/aft and left/right balance, mean
            elevation angle (the laser rings they fall on), mean log intensity, mean |n_z|; and
            velocity6 (motion distortion)
  both      stored and physics

Usage: scripts/suite_input_probe.py [--out results/suite/input-probe.md] jobs/suite/*.yaml
"""
import argparse
import glob
import os
import sys

import h5py
import numpy as np
import yaml
from scipy.ndimage import uniform_filter1d

KAPPA_DEFAULT = 10
SLOW = 101
LAMBDAS = [0.01, 0.1, 1.0, 10.0, 100.0]
DOFS = {"z": 2, "roll": 3, "pitch": 4}


def physics_features(kp):
    p, n, flags, intensity = kp[:, :3], kp[:, 3:6], kp[:, 9].astype(int), kp[:, 7]
    r = np.linalg.norm(p, axis=1) + 1e-9
    cos_incidence = np.abs((n * (p / r[:, None])).sum(1))
    elevation = np.arctan2(p[:, 2], np.linalg.norm(p[:, :2], axis=1) + 1e-9)
    out = []
    for m in [(flags & 4) > 0, ((flags & 1) > 0) & ((flags & 4) == 0)]:
        if m.sum() < 5:
            out += [0.0] * 10
            continue
        out += [m.mean(), r[m].mean(), r[m].std(), cos_incidence[m].mean(), p[m, 2].mean(),
                p[m, 0].mean() / r[m].mean(), p[m, 1].mean() / r[m].mean(), elevation[m].mean(),
                np.log1p(intensity[m]).mean(), np.abs(n[m, 2]).mean()]
    return out


def window_slow(per_frame, rows, kappa):
    # the window of row i (tau = kappa + i) covers frames tau-kappa+1 .. tau
    c = np.vstack([np.zeros((1, per_frame.shape[1])), np.cumsum(per_frame, axis=0)])
    w = np.array([(c[i + kappa + 1] - c[i + 1]) / kappa for i in range(rows)])
    return uniform_filter1d(w, SLOW, axis=0, mode="nearest")


def load_sequence(path, kappa):
    with h5py.File(path, "r") as f:
        xi = f["errors/xi"][()]
        stored = np.hstack([f["extract/features/" + k][()] for k in sorted(f["extract/features"].keys())])
        velocity = f["odometry/velocity"][()]
        kp = f["extract/keypoints"]
        physics = np.array([physics_features(kp[k][()]) for k in sorted(kp.keys())])
    rows = xi.shape[0]
    return {
        "xi": xi,
        "stored": window_slow(np.hstack([stored, velocity]), rows, kappa),
        "physics": window_slow(np.hstack([physics, velocity]), rows, kappa),
    }


def ridge_fit(X, y, lam):
    mu, sd = X.mean(0), X.std(0) + 1e-12
    Xn = (X - mu) / sd
    w = np.linalg.solve(Xn.T @ Xn + lam * len(y) * np.eye(X.shape[1]), Xn.T @ (y - y.mean()))
    return lambda Z: y.mean() + ((Z - mu) / sd) @ w


def captured(slow, pred):
    return 1.0 - np.sum((slow - pred) ** 2) / np.sum(slow ** 2)


def inputs_of(seq, which):
    return np.hstack([seq["stored"], seq["physics"]]) if which == "both" else seq[which]


def loso(seqs, d, which, lam=None):
    """Mean captured share over held-out sequences; lam None = chosen by inner LOSO per fold."""
    scores = []
    for h in range(len(seqs)):
        train = [s for i, s in enumerate(seqs) if i != h]
        slow = uniform_filter1d(seqs[h]["xi"][:, d], SLOW, mode="nearest")
        y = np.hstack([s["xi"][:, d] for s in train])
        if which == "constant":
            scores.append(captured(slow, np.full_like(slow, y.mean())))
            continue
        chosen = lam
        if chosen is None:
            chosen = max(LAMBDAS, key=lambda l: loso(train, d, which, l)) if len(train) >= 3 else LAMBDAS[-1]
        model = ridge_fit(np.vstack([inputs_of(s, which) for s in train]), y, chosen)
        scores.append(captured(slow, model(inputs_of(seqs[h], which))))
    return float(np.mean(scores))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="results/suite/input-probe.md")
    ap.add_argument("jobs", nargs="+")
    a = ap.parse_args()
    lines = []
    for job in a.jobs:
        spec = yaml.safe_load(open(job))
        out, kappa = spec["output"], int(spec.get("kappa", KAPPA_DEFAULT))
        paths = sorted(p for p in glob.glob(os.path.join(out, "store", "*.h5"))
                       if not os.path.basename(p).startswith("cv"))
        if len(paths) < 3:
            print(f"{job}: no stores under {out}/store, skipped", file=sys.stderr)
            continue
        print(f"{job}: {len(paths)} sequences", file=sys.stderr)
        seqs = [load_sequence(p, kappa) for p in paths]
        for dof, d in DOFS.items():
            row = [loso(seqs, d, w) for w in ("constant", "stored", "physics", "both")]
            lines.append(f"| `{os.path.basename(job)[:-5]}` | {dof} | " + " | ".join(f"{v:+.2f}" for v in row) + " |")
            print(lines[-1], file=sys.stderr)
    with open(a.out, "w") as f:
        f.write("# Do scene-physics inputs predict a new sequence's slow error? (issue #16, item 4)\n\n")
        f.write("Written by `scripts/suite_input_probe.py jobs/suite/*.yaml` from the suite's stores. Per\n"
                "configuration and DOF: the share of a held-out sequence's low-passed (101-frame) window error\n"
                "energy that leave-one-sequence-out ridge regression removes (1 all, 0 none, below 0 worse than\n"
                "no correction), mean over the held-out sequences; the ridge penalty is chosen by an inner\n"
                "leave-one-sequence-out on the training sequences. Input sets are described in the script.\n\n")
        f.write("| configuration | DOF | constant | stored features | physics inputs | both |\n|---|---|---|---|---|---|\n")
        f.write("\n".join(lines) + "\n")
    print(f"table: {a.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
