#!/usr/bin/env python3
"""One table for the correction's benchmark suite (scripts/suite.sh writes what it reads).

For each suite job with results on disk: the uncorrected drift, the default correction (total
change, sequences improved, sequences made worse by more than 10 % of their drift, the worst
per-sequence change), every variant run beside it (the paper's settings first), the GP on every
DOF without selection, the other sequences' constant and the oracle z/roll/pitch correction (from
diagnosis.json), the share of the oracle's gain the default captures, and which correction each
outer fold chose per DOF (from store/cv.h5). Then the issue's acceptance checks over the suite.

    scripts/suite_table.py --out results/suite/README.md jobs/suite/*.yaml
"""
import argparse
import glob
import json
import os
import re
import sys
from collections import Counter

ORACLE = "oracle z, roll, pitch (the paper's DOF)"
CONSTANT = "baseline constant: mean error of the other sequences (z, roll, pitch)"
GP_ALL = "the cv stage's GP, every DOF corrected (no model selection)"

# The acceptance thresholds (#16).
MAX_TOTAL_INCREASE = 1.0  # % of the uncorrected total drift
MAX_SEQUENCE_INCREASE = 10.0  # % of a sequence's own drift
# Variant columns run with older code or with the calibrate stage off (sessions 10-17): kept, in
# their own table, but not comparable to today's default.
HISTORICAL = {"calibrated-constant", "calibrated-constant-always", "calibrated-constant-scale-1",
              "calibrated-min-range-0", "calibrated-min-range-12", "calibrated-min-range-8",
              "calibrated-min-range-8-constant", "calibrated-min-range-8-scale-1",
              "calibrated-min-range-8-scale-1-constant", "calibration-over-gp", "constant-after-calibration",
              "effect-off", "gated", "gp-seed", "no-gate", "per-window"}
MIN_MEAN_CAPTURE = 0.5  # of the oracle z/roll/pitch gain, averaged over the suite


def job_output(path):
    with open(path) as f:
        for line in f:
            m = re.match(r"^output:\s*(\S+)", line)
            if m:
                return m.group(1)
    raise SystemExit(f"{path}: no output: line")


def comment_of(path):
    with open(path) as f:
        first = f.readline()
    return first.split(":", 1)[1].strip() if first.startswith("#") and ":" in first else ""


def load_json(path):
    with open(path) as f:
        return json.load(f)


def report_summary(report):
    """Total drift before/after and the per-sequence relative changes (%)."""
    before = report["total"]["odometry"]["t_err_pct"]
    after = report["total"]["corrected"]["t_err_pct"]
    changes = []
    for s in report["sequences"]:
        b = s["odometry"]["t_err_pct"]
        a = s.get("corrected", {}).get("t_err_pct")
        if b is None or a is None or b != b or a != a or b <= 0:
            continue
        changes.append((s["name"], 100.0 * (a - b) / b))
    return before, after, changes


def choices_from_store(store_dir):
    """Counter of (dof, correction) over the outer folds, or None without h5py or cv.h5."""
    path = os.path.join(store_dir, "cv.h5")
    try:
        import h5py
    except ImportError:
        return None
    if not os.path.exists(path):
        return None
    out = {}
    with h5py.File(path, "r") as f:
        if "cv" not in f:
            return None
        for seq in f["cv"]:
            for dof in f["cv"][seq]:
                c = f["cv"][seq][dof].attrs.get("correction", b"gp")
                c = c.decode() if isinstance(c, bytes) else str(c)
                out.setdefault(dof, Counter())[c] += 1
    # Which correction the correct stage applied to each held-out sequence (calibrate stage).
    for seq in os.listdir(store_dir):
        path = os.path.join(store_dir, seq, "corrected.h5")
        if not os.path.exists(path):
            continue
        with h5py.File(path, "r") as f:
            s = f["corrected"].attrs.get("source", b"gp") if "corrected" in f else b"gp"
            s = s.decode() if isinstance(s, bytes) else str(s)
            out.setdefault("source", Counter())[s] += 1
    return out


def choices(out_dir):
    """The folds' choices from the store, kept in <output>/choices.json beside the report so the
    table can be rewritten where the stores (not committed) are absent, e.g. on a fresh clone."""
    cache = os.path.join(out_dir, "choices.json")
    found = choices_from_store(os.path.join(out_dir, "store"))
    if found is not None:
        with open(cache, "w") as f:
            json.dump({dof: dict(c) for dof, c in sorted(found.items())}, f, indent=1, sort_keys=True)
            f.write("\n")
        return found
    if os.path.exists(cache):
        return {dof: Counter(c) for dof, c in load_json(cache).items()}
    return None


def pct(after, before):
    return 100.0 * (after - before) / before if before else float("nan")


def variant_cells(r, names):
    """One configuration's cells for these variant columns: total change (its worst sequence)."""
    cells = []
    for v in names:
        if v in r["variants"]:
            va, vch = r["variants"][v]
            vw = max((c for _, c in vch), default=float("nan"))
            cells.append(f"{pct(va, r['before']):+.1f} % (worst {vw:+.0f} %)")
        else:
            cells.append("")
    return cells


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("jobs", nargs="+")
    a = ap.parse_args()

    rows, checks, variants_seen = [], [], []
    variant_settings = {}  # name -> the --set overrides it ran with (its settings.txt)
    for job in a.jobs:
        out = job_output(job)
        rep_path = os.path.join(out, "report.json")
        if not os.path.exists(rep_path):
            continue
        name = os.path.basename(job)[:-5]
        rep = load_json(rep_path)
        before, after, changes = report_summary(rep)
        diag = load_json(os.path.join(out, "diagnosis.json")) if os.path.exists(os.path.join(out, "diagnosis.json")) else {}
        corr = {c["label"]: c["t_err_pct"] for c in diag.get("corrections", [])}
        variants = {}
        for vdir in sorted(glob.glob(os.path.join(out, "variants", "*"))):
            vrep = os.path.join(vdir, "report.json")
            if os.path.exists(vrep):
                vb, va, vch = report_summary(load_json(vrep))
                variants[os.path.basename(vdir)] = (va, vch)
                if os.path.basename(vdir) not in variants_seen:
                    variants_seen.append(os.path.basename(vdir))
                settings_file = os.path.join(vdir, "settings.txt")
                if os.path.exists(settings_file):
                    variant_settings.setdefault(os.path.basename(vdir), open(settings_file).read().strip())
        frames = sum(s["frames"] for s in rep["sequences"])
        wall = None
        if os.path.exists(os.path.join(out, "wall_seconds.txt")):
            wall = int(open(os.path.join(out, "wall_seconds.txt")).read().strip() or 0)
        oracle = corr.get(ORACLE)
        gain = before - after
        capture = gain / (before - oracle) if oracle is not None and before - oracle > 0 else float("nan")
        worse = [c for _, c in changes if c > MAX_SEQUENCE_INCREASE]
        worst = max(changes, key=lambda c: c[1]) if changes else ("-", float("nan"))
        rows.append(dict(name=name, job=job, comment=comment_of(job), seqs=len(rep["sequences"]), frames=frames,
                         before=before, after=after, changes=changes, worse=worse, worst=worst, oracle=oracle,
                         constant=corr.get(CONSTANT), gp_all=corr.get(GP_ALL), capture=capture, variants=variants,
                         choices=choices(out), wall=wall))

    if not rows:
        raise SystemExit("suite_table: no configuration has results on disk (run scripts/suite.sh)")

    variants_seen.sort(key=lambda v: (v != "paper", v))  # the paper's setting first
    older = [v for v in variants_seen if v in HISTORICAL]
    variants_seen = [v for v in variants_seen if v not in HISTORICAL]
    md = ["# The correction's benchmark suite", "",
          "Written by `scripts/suite_table.py` from what `scripts/suite.sh` ran (`scripts/suite.sh` runs every",
          "job in `jobs/suite/`, `--full` adds `jobs/suite/full/`). Every configuration is simulated with its",
          "own sensor unit (seed). The correction's defaults are judged here, so settings were compared on",
          "these configurations (`exploration.md`, and the per-metre constant below); a configuration whose",
          "job file says it was added after a choice had its first run held out from that choice. Drift is the",
          "devkit's total t_err (segment-weighted); changes are relative to the uncorrected odometry.", "",
          "| configuration | seqs / frames | uncorrected | **default** | improved / worse >10 % | worst sequence |"
          + "".join(f" {v} |" for v in variants_seen)
          + " GP, no selection | others' constant | oracle z/roll/pitch | captured of oracle |",
          "|---|---|---|---|---|---|" + "---|" * len(variants_seen) + "---|---|---|---|"]
    for r in rows:
        improved = sum(1 for _, c in r["changes"] if c < 0)
        cells = [f"`{r['name']}`", f"{r['seqs']} / {r['frames']}", f"{r['before']:.4f} %",
                 f"**{r['after']:.4f} % ({pct(r['after'], r['before']):+.1f} %)**",
                 f"{improved} / {len(r['worse'])} of {len(r['changes'])}",
                 f"{r['worst'][0]} {r['worst'][1]:+.1f} %"]
        cells += variant_cells(r, variants_seen)
        for key in ("gp_all", "constant", "oracle"):
            cells.append(f"{pct(r[key], r['before']):+.1f} %" if r[key] is not None else "")
        cells.append(f"{100 * r['capture']:.0f} %" if r["capture"] == r["capture"] else "")
        md.append("| " + " | ".join(cells) + " |")

    md += ["", "What each variant column ran (`scripts/suite.sh --variant NAME 'key=value ...'`: cv and what",
           "follows on the default run's stores, the default settings with these overrides):", ""]
    for v in variants_seen:
        md.append(f"- `{v}`: `{variant_settings.get(v, '?')}`")
    if older:
        md += ["", "## Older variants", "",
               "Run with older code or with the calibrate stage off (sessions 10-17), so not comparable to",
               "today's default; each column's change is against the uncorrected odometry, as above.", "",
               "| configuration | uncorrected |" + "".join(f" {v} |" for v in older),
               "|---|---|" + "---|" * len(older)]
        for r in rows:
            md.append("| " + " | ".join([f"`{r['name']}`", f"{r['before']:.4f} %"] + variant_cells(r, older)) + " |")
        md += ["", "What they ran:", ""]
        for v in older:
            md.append(f"- `{v}`: `{variant_settings.get(v, '?')}`")
    md += ["", "What each configuration is:", ""]
    for r in rows:
        wall = f" One `debias run` {r['wall'] // 60} min {r['wall'] % 60} s." if r["wall"] else ""
        md.append(f"- `{r['name']}` (`{r['job']}`): {r['comment']}{wall}")

    md += ["", "## Which correction each outer fold chose", "",
           "Per DOF, how many of the leave-one-sequence-out folds applied the GP, a constant (the training",
           "sequences' error per metre times the window's length, `stages.cv.constant: per_metre`, possibly",
           "shrunk) or nothing: chosen by the inner cross-validation on that",
           "fold's training sequences alone (`stages.cv.selection: inner_cv`), never on the held-out one.",
           "`corrected by`: how many held-out sequences the correct stage gave the odometry rerun with the",
           "other drives' per-laser calibration (`calibration`, the calibrate stage) or the cv stage's",
           "correction (`gp`, whose choices the DOF columns count).", "",
           "| configuration | corrected by | z | roll | pitch | other DOF |", "|---|---|---|---|---|---|"]
    for r in rows:
        ch = r["choices"] or {}
        def fmt(d):
            return ", ".join(f"{k} {v}" for k, v in sorted(ch.get(d, {}).items())) if d in ch else ""
        other = "; ".join(f"{d}: {fmt(d)}" for d in ch if d not in ("z", "roll", "pitch", "source"))
        md.append(f"| `{r['name']}` | {fmt('source')} | {fmt('z')} | {fmt('roll')} | {fmt('pitch')} | {other} |")

    md += ["", "## Do no harm: the acceptance checks (issue #16)", ""]
    ok_all = True
    for r in rows:
        total_ok = pct(r["after"], r["before"]) <= MAX_TOTAL_INCREASE
        seq_ok = not r["worse"]
        ok_all &= total_ok and seq_ok
        md.append(f"- `{r['name']}`: total {pct(r['after'], r['before']):+.1f} % "
                  f"({'ok' if total_ok else 'FAILS'}: at most +{MAX_TOTAL_INCREASE:.0f} %); "
                  f"sequences worse by more than {MAX_SEQUENCE_INCREASE:.0f} %: {len(r['worse'])} "
                  f"({'ok' if seq_ok else 'FAILS'})")
    captures = [r["capture"] for r in rows if r["capture"] == r["capture"]]
    gains = sum(r["before"] - r["after"] for r in rows if r["oracle"] is not None)
    oracle_gains = sum(r["before"] - r["oracle"] for r in rows if r["oracle"] is not None)
    mean_capture = sum(captures) / len(captures) if captures else float("nan")
    md.append(f"- captured of the oracle z/roll/pitch gain, mean over configurations: {100 * mean_capture:.0f} % "
              f"(ratio of summed gains: {100 * gains / oracle_gains:.0f} %; "
              f"{'ok' if mean_capture >= MIN_MEAN_CAPTURE else 'FAILS'}: at least {100 * MIN_MEAN_CAPTURE:.0f} %)")
    ok_all &= mean_capture >= MIN_MEAN_CAPTURE
    # The same two measures for each variant column, so that comparing settings needs no hand count.
    for v in variants_seen:
        ran = [r for r in rows if v in r["variants"]]
        caps = [(r["before"] - r["variants"][v][0]) / (r["before"] - r["oracle"]) for r in ran
                if r["oracle"] is not None and r["before"] - r["oracle"] > 0]
        fails = [r["name"] for r in ran if pct(r["variants"][v][0], r["before"]) > MAX_TOTAL_INCREASE
                 or any(c > MAX_SEQUENCE_INCREASE for _, c in r["variants"][v][1])]
        md.append(f"- variant `{v}`: captured {100 * sum(caps) / len(caps):.0f} % of the oracle's gain (mean over "
                  f"{len(caps)} configurations); failing a check: {len(fails)}"
                  + (f" ({', '.join(fails)})" if fails else ""))
    md += ["", f"All checks: {'pass' if ok_all else 'not all pass'}.", "",
           "**The constant is a rate per metre (session 10).** A sensor's bias drifts the odometry per metre",
           "driven, not per frame: over the suite's sequences the window errors' rate per metre varies far less",
           "between sequences than their mean per window, which follows each drive's speed. So the constant",
           "candidate is the training errors' sum over the summed window lengths, applied to each window",
           "times its own length (a stop gets none). The `per-window` column is the previous default",
           "(`stages.cv.constant: per_window`) on the same stores; `others' constant` is diagnose's plain",
           "per-window mean of the other sequences, without selection. Found on the stores of",
           "worlds-six, worlds-default and worlds-many (and checked across all twelve with",
           "`scripts/suite_bias_ceiling.py`) before worlds-mixed-speed and worlds-default-c were first run.", "",
           "What any correction learned on other sequences could reach here, the population's bias",
           "known exactly and shrunk by the best factor per configuration included, and how much of the",
           "sequences' spread is the odometry's own random walk: `bias-ceiling.md`",
           "(`scripts/suite_bias_ceiling.py jobs/suite/*.yaml`).", ""]

    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(md))
    os.replace(tmp, a.out)
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
