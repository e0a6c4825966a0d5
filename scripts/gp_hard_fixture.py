#!/usr/bin/python3
"""A hard case for the VFE bound, from real pipeline features (tests/gp/fixtures/vfe_hard_azimuth16.txt).

Two 16-D roll fits of the sim-kitti CV (folds 01 and 03, feature azimuth16) once ended at bound
values of +3.4e5 and +1.7e6, above any possible log marginal likelihood. Their inputs are
histograms with many exact ties (empty bins, empty rows) and the optimizer had driven length
scales to e^-14..e^-40 (standardized units), where |x/l|^2 ~ 1e20 and the kernel's
|a|^2 + |b|^2 - 2 a.b expansion returned garbage. This script keeps 300 random training rows of
fold 01, standardized as fit_gp does on the whole fold, and the hyperparameters of both failures.

Usage: scripts/gp_hard_fixture.py <store dir, e.g. results/sim-kitti/store> [output file]
(reads the store only; the committed fixture was made from the sim-kitti run of 2026-12-13).
"""
import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from gp_fixtures import write  # noqa: E402

KAPPA = 10
ROLL = 3
# log l_1..16, log sf, log sn (standardized units) of the two failed fits (bench_gp_fit --fit_csv).
FAILED = [
    [0.973, 2.17, -13.8, -5.58, -6.71, -5.11, -14.5, -1.29, -14.9, -9.43, -11.5, -21.2, -1.62, 1.19, -0.327, -23.9,
     -2.713, -0.2236],
    [21.3, -35.7, -12.8, 1.05, -25.2, -3.53, -18.3, 18.9, 4.74, -40.6, -17.3, -30.4, -34.4, -33.3, -28, -3.69,
     -3.047, -0.2476],
]


def main():
    store = Path(sys.argv[1])
    out = Path(sys.argv[2]) if len(sys.argv) > 2 else \
        Path(__file__).resolve().parent.parent / "tests/gp/fixtures/vfe_hard_azimuth16.txt"
    X, y = [], []
    for s in range(11):
        if s == 1:
            continue
        with h5py.File(store / f"{s:02d}.h5", "r") as f:
            X.append(f["extract/features/azimuth16"][()][KAPPA:])
            y.append(f["errors/xi"][()][:, ROLL])
    X, y = np.vstack(X), np.concatenate(y)
    Xs = (X - X.mean(0)) / X.std(0, ddof=1)
    ys = (y - y.mean()) / y.std(ddof=1)
    rng = np.random.default_rng(7)
    idx = np.sort(rng.choice(len(y), 300, replace=False))
    zero = np.flatnonzero(X.sum(1) == 0)[:3]  # empty histograms: exact duplicate rows
    idx = np.unique(np.concatenate([idx, zero]))
    write(out, [("X", Xs[idx]), ("y", ys[idx]), ("theta", np.array(FAILED))])


if __name__ == "__main__":
    main()
