#!/usr/bin/env python3
"""The calibrate stage over the correction's suite: per configuration the uncorrected drift, the
default correction's, and the calibrate variants' (scripts/suite.sh --variant calibrated
'stages.calibrate.enabled=true' ...; results/suite/calibration.md names them), with which held-out
sequences each variant gave the calibrated odometry (`+c`: with the per-metre constant on top).
Markdown on stdout.

Usage: scripts/suite_calibration_table.py [--variants a,b,...] jobs/suite/*.yaml
"""
import argparse
import os
import re

import h5py

ROW = re.compile(r"^\| (\S+) \| (\d+) \| ([\d.]+) \| ([\d.]+|-) \|")
TOTAL = re.compile(r"^\| \*\*Total \(all segments\)\*\* \| \d+ \| ([\d.]+) \| ([\d.]+|-) \|")


def read(report):
    seqs, total = {}, None
    for line in open(report):
        if m := ROW.match(line):
            seqs[m.group(1)] = (float(m.group(3)), float(m.group(4)))
        if m := TOTAL.match(line):
            total = (float(m.group(1)), float(m.group(2)))
    return seqs, total


def cell(out):
    report = os.path.join(out, "report.md")
    if not os.path.exists(report):
        return "", None, None
    seqs, (before, after) = read(report)
    worst = max(seqs.items(), key=lambda kv: kv[1][1] / kv[1][0])
    applied = []
    store = os.path.join(out, "store")
    for s in sorted(seqs):
        path = os.path.join(store, s, "corrected.h5")
        if os.path.exists(path):
            with h5py.File(path, "r") as f:
                text = lambda v: v.decode() if isinstance(v, bytes) else v
                src = text(f["corrected"].attrs.get("source", b"gp"))
                why = text(f["corrected"].attrs.get("calibration", b""))
                if src == "calibration":
                    applied.append(s + (" +c" if why.startswith("calibration with") else ""))
    change = 100 * (after / before - 1)
    text = (f"{after:.4f} % ({change:+.1f} %), worst {worst[0]} {100 * (worst[1][1] / worst[1][0] - 1):+.0f} %; "
            f"calibrated: {', '.join(applied) if applied else 'none'}")
    return text, change, 100 * (worst[1][1] / worst[1][0] - 1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--variants", default="calibrated-min-range-0,calibrated-min-range-8,calibrated-min-range-8-scale-1,calibrated-constant,calibrated-min-range-8-constant")
    ap.add_argument("jobs", nargs="+")
    a = ap.parse_args()
    variants = a.variants.split(",")
    print("| configuration | uncorrected | default | " + " | ".join(f"`{v}`" for v in variants) + " |")
    print("|---|---|---|" + "---|" * len(variants))
    fails = {v: [] for v in ["default"] + variants}
    for job in a.jobs:
        name = os.path.basename(job)[:-5]
        out = next(line.split(":", 1)[1].strip() for line in open(job) if line.startswith("output:"))
        if not os.path.exists(os.path.join(out, "report.md")):
            continue
        _, (before, after) = read(os.path.join(out, "report.md"))
        cells = []
        for label, path in [("default", out)] + [(v, os.path.join(out, "variants", v)) for v in variants]:
            text, change, worst = cell(path)
            if label == "default":
                text = text.split("; calibrated")[0]
            cells.append(text)
            if change is not None and (change > 1.0 or worst > 10.0):
                fails[label].append(name)
        print(f"| `{name}` | {before:.4f} % | " + " | ".join(cells) + " |")
    print()
    for label, names in fails.items():
        print(f"- `{label}`: failing issue #16's checks (total at most +1 %, no sequence worse by more than "
              f"10 %) on {len(names)}: {', '.join(names) if names else 'none'}")


if __name__ == "__main__":
    main()
