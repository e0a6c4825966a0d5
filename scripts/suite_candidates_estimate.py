#!/usr/bin/env python3
"""What the suite would get if the correct stage weighed two runs' calibrations as candidates,
estimated from what is on disk: per held-out drive, the outcome of the run (the default's
results/suite/<config> or a variant's) whose applied calibration had the larger mean inner gain
(the "fell by X %" of store/<seq>/corrected.h5's calibration attribute; a run that did not apply
the calibration counts 0). Only the training drives' evidence picks, never the held-out drive's
truth. An estimate, not a run of such a rule: a configuration's total is approximated by the
frame-weighted mean of its sequences' drift ratios, and both candidates' constants are kept as
each run decided them.

Usage: scripts/suite_candidates_estimate.py VARIANT    (e.g. cal-plane-05; markdown on stdout)
"""
import glob
import json
import os
import re
import sys

import h5py

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import suite_table as st  # noqa: E402


def inner_gain(store, seq):
    path = os.path.join(store, seq, "corrected.h5")
    if not os.path.exists(path):
        return 0.0
    attrs = h5py.File(path, "r")["corrected"].attrs
    text = lambda v: v.decode() if isinstance(v, bytes) else str(v)
    if text(attrs["source"]) != "calibration":
        return 0.0
    m = re.search(r"fell by ([\d.]+) %", text(attrs.get("calibration", "")))
    return float(m.group(1)) if m else 0.0


def main():
    variant = sys.argv[1]
    print(f"| configuration | default: captured of the oracle | `{variant}` | both as candidates (estimate) | its worst sequence |")
    print("|---|---|---|---|---|")
    caps = {"default": [], "variant": [], "both": []}
    for job in sorted(glob.glob("jobs/suite/*.yaml")):
        out = st.job_output(job)
        vout = os.path.join(out, "variants", variant)
        if not os.path.exists(os.path.join(vout, "report.json")):
            continue
        rep, vrep = st.load_json(os.path.join(out, "report.json")), st.load_json(os.path.join(vout, "report.json"))
        diag = st.load_json(os.path.join(out, "diagnosis.json"))
        oracle = {c["label"]: c["t_err_pct"] for c in diag.get("corrections", [])}.get(st.ORACLE)
        before = rep["total"]["odometry"]["t_err_pct"]
        if oracle is None or before <= oracle:
            continue
        vseqs = {s["name"]: s for s in vrep["sequences"]}
        plain = chosen = 0.0
        worst = ("-", float("-inf"))
        for s in rep["sequences"]:
            pick = vseqs[s["name"]] if inner_gain(os.path.join(vout, "store"), s["name"]) > inner_gain(
                os.path.join(out, "store"), s["name"]) else s
            b, a = s["odometry"]["t_err_pct"], pick["corrected"]["t_err_pct"]
            plain += s["frames"] * b
            chosen += s["frames"] * a
            if 100 * (a - b) / b > worst[1]:
                worst = (s["name"], 100 * (a - b) / b)
        cap = lambda after: (before - after) / (before - oracle)
        row = (cap(rep["total"]["corrected"]["t_err_pct"]), cap(vrep["total"]["corrected"]["t_err_pct"]),
               cap(before * chosen / plain))
        for k, c in zip(caps, row):
            caps[k].append((os.path.basename(job)[:-5], c))
        print(f"| `{os.path.basename(job)[:-5]}` | {100 * row[0]:.0f} % | {100 * row[1]:.0f} % | {100 * row[2]:.0f} % | "
              f"{worst[0]} {worst[1]:+.1f} % |")
    for name, skip in (("all", set()), ("without worlds-xlarge", {"worlds-xlarge"})):
        means = {k: sum(c for n, c in v if n not in skip) / len([1 for n, _ in v if n not in skip]) for k, v in caps.items()}
        print(f"\nMean capture over {name}: default {100 * means['default']:.1f} %, `{variant}` "
              f"{100 * means['variant']:.1f} %, both as candidates {100 * means['both']:.1f} % (estimate).")


if __name__ == "__main__":
    main()
