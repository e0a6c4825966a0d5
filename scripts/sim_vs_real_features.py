#!/usr/bin/env python3
"""Keypoints and per-frame features, simulated vs real, read from debias stores (`/extract`).

Used by sim_vs_real.py (section of results/sim-vs-real.md); also runs alone:
  sim_vs_real_features.py REAL_STORE SIM_STORE [--long-store DIR] [--sequences 00 01 ...]
Each store is a folder of <seq>.h5 written by `debias extract` (schemas/store.md). REAL and SIM
hold the same frames (the real snippets and the simulator along the same ground truth); the
optional long store (e.g. results/sim-kitti-short/store) shows how far those few frames stand
for a long simulated drive.
"""
import argparse
import glob
import os

import h5py
import numpy as np

PLANAR, INTENSITY, GROUND = 1, 2, 4
# Features of the paper's GP inputs first, then the registry's candidates.
FEATURE_ORDER = ["normals3", "azimuth16", "counts4", "information6", "degeneracy3", "normal_scatter3",
                 "mean_normal3", "normal_histogram10", "planar_azimuth16", "range_stats6"]
DIM_NAMES = {
    "normals3": ["abs(n_x)", "abs(n_y)", "abs(n_z)"],
    "counts4": ["kept", "planar/M", "intensity/M", "ground"],
    "degeneracy3": ["all", "translation", "rotation"],
    "range_stats6": ["mean r", "std r", "median r", "r<10", "r>30", "mean z"],
    "normal_histogram10": [f"h{i}" for i in range(8)] + ["0.7-0.9", ">=0.9"],
    "mean_normal3": ["x", "y", "z"],
}


def load_store(folder, sequences, every=1, first_frames=0):
    """Per-frame rows of every sequence: stats, features, keypoint summaries, thresholds."""
    out = {"stats": [], "features": {}, "kp": [], "eps": []}
    for seq in sequences:
        path = os.path.join(folder, seq + ".h5")
        if not os.path.exists(path):
            continue
        with h5py.File(path, "r") as h:
            e = h["extract"]
            out["eps"].append((seq, float(e.attrs["eps_intensity"]), float(e.attrs["eps_planarity"])))
            stats = e["stats"][()]
            n = min(first_frames, stats.shape[0]) if first_frames > 0 else stats.shape[0]
            frames = range(0, n, every)
            out["stats"].append(stats[list(frames)])
            for name in e["features"]:
                out["features"].setdefault(name, []).append(e["features"][name][()][list(frames)])
            for k in frames:
                kp = e["keypoints"][f"{k:06d}"][()]
                flags = kp[:, 9].astype(np.int64)
                r = np.linalg.norm(kp[:, :3], axis=1)
                planar = (flags & PLANAR) > 0
                out["kp"].append([np.mean(planar), np.mean((flags & INTENSITY) > 0), np.mean((flags & GROUND) > 0),
                                  np.median(r), np.median(kp[planar, 6]) if planar.any() else np.nan,
                                  np.median(kp[:, 7]), np.mean(np.abs(kp[planar, 5]) > 0.9) if planar.any() else np.nan])
    if not out["stats"]:
        return None
    out["stats"] = np.concatenate(out["stats"])
    out["features"] = {k: np.concatenate(v) for k, v in out["features"].items()}
    out["kp"] = np.array(out["kp"])
    return out


def frame_table(R, S, L):
    """Keypoint selection per frame: mean over frames."""
    def cols(D):
        st, kp = D["stats"], D["kp"]
        return [st[:, 1] / st[:, 0], st[:, 2] / st[:, 1], st[:, 3] / st[:, 0], kp[:, 0], kp[:, 1], kp[:, 2],
                kp[:, 3], kp[:, 4], kp[:, 5], kp[:, 6]]
    names = ["keypoints / points (kept fraction)", "planar / keypoints (stats)", "ground points / points",
             "keypoints flagged planar", "keypoints flagged intensity", "keypoints flagged ground",
             "median keypoint range [m]", "median planarity (l1+l2+l3)/l1 of planar keypoints",
             "median I r^2 of keypoints [m^2]", "planar keypoints with abs(n_z) > 0.9"]
    head = "| statistic (mean over frames) | sim | real |" + (" sim, long drive |" if L else "")
    L_ = ["", head, "|---|---|---|" + ("---|" if L else "")]
    cr, cs = cols(R), cols(S)
    cl = cols(L) if L else None
    for i, n in enumerate(names):
        row = f"| {n} | {np.nanmean(cs[i]):.3f} | {np.nanmean(cr[i]):.3f} |"
        if L:
            row += f" {np.nanmean(cl[i]):.3f} |"
        L_.append(row)
    return L_


def feature_table(R, S, L):
    """Per feature dimension: mean and spread over frames, and the gap in units of the spread."""
    rows = ["", "| feature | dim | sim mean | sim sd | real mean | real sd | (sim-real)/sd |"
            + (" long-drive mean |" if L else ""), "|---|---|---|---|---|---|---|" + ("---|" if L else "")]
    flagged = []
    names = [n for n in FEATURE_ORDER if n in R["features"] and n in S["features"]]
    names += sorted(set(R["features"]) & set(S["features"]) - set(names))
    for name in names:
        fr, fs = R["features"][name], S["features"][name]
        fl = L["features"].get(name) if L else None
        for d in range(fr.shape[1]):
            dim = DIM_NAMES.get(name, [str(i) for i in range(fr.shape[1])])[d]
            mr, sr, ms, ss = fr[:, d].mean(), fr[:, d].std(), fs[:, d].mean(), fs[:, d].std()
            sd = np.sqrt(0.5 * (sr ** 2 + ss ** 2))
            z = (ms - mr) / sd if sd > 0 else 0.0
            row = f"| {name} | {dim} | {ms:.4g} | {ss:.3g} | {mr:.4g} | {sr:.3g} | {z:+.1f} |"
            if L and fl is not None:
                row += f" {fl[:, d].mean():.4g} |"
            rows.append(row)
            if abs(z) > 2:
                flagged.append((name, dim, z, ms, mr))
    return rows, flagged


def section(real_store, sim_store, sequences, long_store=None, first_frames=0):
    R, S = load_store(real_store, sequences), load_store(sim_store, sequences, first_frames=first_frames)
    if R is None or S is None:
        return ["", "## Keypoints and features", "", f"(no stores in {real_store} / {sim_store})"]
    L = load_store(long_store, [os.path.basename(p)[:-3] for p in sorted(glob.glob(os.path.join(long_store, "[0-9]*.h5")))],
                   every=10) if long_store and os.path.isdir(long_store) else None
    out = ["", "## Keypoints", "",
           f"`debias extract` with the snippets' settings (`eps_intensity: auto`, `eps_planarity: auto`,",
           "`target_fraction: 0.05`) on both sides, same frames. The thresholds are chosen per sequence to keep",
           "5 % of the points, so the kept fraction matches by construction; what can differ is which points",
           "are kept and the thresholds it takes to keep them."]
    if L:
        shown = os.path.relpath(long_store, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
        out += [f"\"sim, long drive\": every 10th frame of `{shown}` ({len(L['stats'])} frames of {len(L['eps'])} drives)."]
    out += frame_table(R, S, L)
    out += ["", "Thresholds chosen per sequence (eps_I on I r^2 [m^2], eps_p on planarity):", "",
            "| seq | eps_I sim | real | eps_p sim | real |", "|---|---|---|---|---|"]
    real_eps = {s: (i, p) for s, i, p in R["eps"]}
    for s, i, p in S["eps"]:
        if s in real_eps:
            out.append(f"| {s} | {i:.0f} | {real_eps[s][0]:.0f} | {p:.0f} | {real_eps[s][1]:.0f} |")
    rows, flagged = feature_table(R, S, L)
    out += ["", "## Features (`/extract/features`, one row per frame)", "",
            f"Mean and standard deviation over the {len(S['stats'])} simulated and {len(R['stats'])} real frames;",
            "(sim-real)/sd uses the pooled sd of both sides. |gap| > 2 is where the simulator does not look like",
            "KITTI for that input."]
    out += rows
    out += ["", f"{len(flagged)} of {len(rows) - 3} feature dimensions differ by more than 2 sd; the largest gaps:", ""]
    for name, dim, z, ms, mr in sorted(flagged, key=lambda f: -abs(f[2]))[:12]:
        out.append(f"- `{name}` {dim}: sim {ms:.4g}, real {mr:.4g} ({z:+.1f} sd)")
    out += ["", "What the gaps mean for the bias study, and what in the simulator causes them: `results/sim/sim-vs-real-notes.md`."]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("real_store")
    ap.add_argument("sim_store")
    ap.add_argument("--long-store")
    ap.add_argument("--sequences", nargs="+", default=["00", "01", "02", "03", "04", "05"])
    ap.add_argument("--first-frames", type=int, default=0, help="use only the first N frames of SIM_STORE")
    a = ap.parse_args()
    print("\n".join(section(a.real_store, a.sim_store, a.sequences, a.long_store, a.first_frames)))


if __name__ == "__main__":
    main()
