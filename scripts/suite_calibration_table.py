#!/usr/bin/env python3
"""The calibrate stage over the correction's suite: per configuration the uncorrected drift, the
default correction's, and the two calibrate variants' (scripts/suite.sh --variant calibrated
'stages.calibrate.enabled=true' --variant calibrated-always 'stages.calibrate.enabled=true
stages.calibrate.compare_with_gp=false' --variant calibrated-scale-1 'stages.calibrate.enabled=true
stages.calibrate.scale=1'), with which held-out sequences each variant gave the calibrated
odometry. Markdown on stdout.

Usage: scripts/suite_calibration_table.py jobs/suite/*.yaml > results/suite/calibration-table.md
"""
import os
import re
import sys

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
                src = f["corrected"].attrs.get("source", b"gp")
                if (src.decode() if isinstance(src, bytes) else src) == "calibration":
                    applied.append(s)
    change = 100 * (after / before - 1)
    text = (f"{after:.4f} % ({change:+.1f} %), worst {worst[0]} {100 * (worst[1][1] / worst[1][0] - 1):+.0f} %; "
            f"calibrated: {', '.join(applied) if applied else 'none'}")
    return text, change, 100 * (worst[1][1] / worst[1][0] - 1)


def main():
    variants = ["calibrated", "calibrated-always", "calibrated-scale-1"]
    print("| configuration | uncorrected | default (GP) | " + " | ".join(f"`{v}`" for v in variants) + " |")
    print("|---|---|---|" + "---|" * len(variants))
    fails = {v: [] for v in ["default"] + variants}
    for job in sys.argv[1:]:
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
