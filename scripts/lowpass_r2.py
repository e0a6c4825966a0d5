#!/usr/bin/env python3
# Out-of-sample (leave-one-sequence-out) linear R^2 of the kappa-window errors z/roll/pitch on each
# feature set, raw and both low-passed over W frames: how much of the slow error the inputs explain.
# Usage: /usr/bin/python3 scripts/lowpass_r2.py results/sim-kitti [W=101]   (kappa 10, as sim-kitti)
import h5py, numpy as np, sys, glob, os
root = sys.argv[1]; W = int(sys.argv[2]) if len(sys.argv) > 2 else 101
kappa = 10
seqs = sorted(os.path.basename(p)[:-3] for p in glob.glob(root + "/store/[0-9][0-9].h5"))
def ma(x, w):
    # centred moving average with edge renormalisation, per column
    x = np.asarray(x, float); k = np.ones(w)
    out = np.empty_like(x)
    for c in range(x.shape[1]):
        num = np.convolve(x[:, c], k, mode="same"); den = np.convolve(np.ones(len(x)), k, mode="same")
        out[:, c] = num / den
    return out
data = {}
for s in seqs:
    f = h5py.File(f"{root}/store/{s}.h5", "r")
    xi = f["errors/xi"][:]
    feats = {n: f["extract/features/" + n][:] for n in f["extract/features"]}
    feats["velocity6"] = f["odometry/velocity"][:]
    # window mean of inputs over tau-kappa+1..tau -> rows kappa..N-1
    win = {}
    for n, v in feats.items():
        cs = np.cumsum(np.vstack([np.zeros((1, v.shape[1])), v]), axis=0)
        N = len(v); tau = np.arange(kappa, N)
        win[n] = (cs[tau + 1] - cs[tau + 1 - kappa]) / kappa
    data[s] = (xi, win)
names = list(data[seqs[0]][1].keys())
dofs = {"z": 2, "roll": 3, "pitch": 4}
def loso(name, d, lowpass):
    sse = sst = 0
    for h in seqs:
        Xs, ys = [], []
        for s in seqs:
            if s == h: continue
            xi, win = data[s]
            X = win[name]; y = xi[:, d:d+1]
            if lowpass: X = ma(X, W); y = ma(y, W)
            Xs.append(X); ys.append(y)
        X = np.vstack(Xs); y = np.vstack(ys)[:, 0]
        mu = X.mean(0); sd = X.std(0); sd[sd < 1e-12] = 1
        Z = np.hstack([(X - mu) / sd, np.ones((len(X), 1))])
        A = Z.T @ Z; A[:-1, :-1] += 1e-3 * len(X) * np.eye(Z.shape[1] - 1)
        w = np.linalg.solve(A, Z.T @ y)
        xi, win = data[h]; Xh = win[name]; yh = xi[:, d]
        if lowpass: Xh = ma(Xh, W); yh = ma(yh[:, None], W)[:, 0]
        p = np.hstack([(Xh - mu) / sd, np.ones((len(Xh), 1))]) @ w
        m = y.mean()
        sse += ((yh - p) ** 2).sum(); sst += ((yh - m) ** 2).sum()
    return 1 - sse / sst
print(f"low-pass window {W} frames; LOSO linear R^2 of low-passed target on low-passed window inputs")
print("feature".ljust(22), *[f"{k:>9}" for k in dofs], "   (raw:", *[f"{k:>7}" for k in dofs], ")")
for n in names:
    print(n.ljust(22), *[f"{loso(n, d, True):+9.3f}" for d in dofs.values()], "        ", *[f"{loso(n, d, False):+7.3f}" for d in dofs.values()])
