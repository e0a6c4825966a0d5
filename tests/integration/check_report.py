"""Checks a pipeline report: every field present and finite, trajectories loadable, and the
metric recomputed from the written files by `debias evaluate` equal to the report's.

Usage: check_report.py DEBIAS OUTPUT_DIR
"""
import json
import math
import pathlib
import subprocess
import sys

import jsonschema

debias, out = sys.argv[1], pathlib.Path(sys.argv[2])
report = json.loads((out / "report.json").read_text())
schema_path = pathlib.Path(__file__).resolve().parents[2] / "schemas" / "report.schema.json"
jsonschema.validate(report, json.loads(schema_path.read_text()))
FIELDS = ["frames", "segments", "t_err_pct", "r_err_deg_per_100m", "rpe_t_cm", "rpe_r_deg"]


def check_metrics(where, m):
    for f in FIELDS:
        assert f in m, f"{where}: missing {f}"
        assert m[f] is not None and math.isfinite(m[f]), f"{where}: {f} = {m[f]}"


assert report["sequences"], "no sequences in the report"
for s in report["sequences"]:
    for run in ("odometry", "corrected"):
        check_metrics(f"{s['name']}.{run}", s[run])
for run in ("odometry", "corrected"):
    check_metrics(f"total.{run}", report["total"][run])


def load_poses(path):
    rows = [list(map(float, line.split())) for line in path.read_text().splitlines() if line.strip()]
    assert all(len(r) == 12 and all(math.isfinite(v) for v in r) for r in rows), f"{path}: bad pose line"
    return rows


for s in report["sequences"]:
    name = s["name"]
    gt = out / "poses" / "ground_truth" / f"{name}.txt"
    for run in ("odometry", "corrected"):
        traj = out / "poses" / run / f"{name}.txt"
        assert len(load_poses(traj)) == s["frames"], f"{traj}: wrong number of poses"
        ev = out / "recheck" / run / name
        subprocess.run([debias, "evaluate", "--gt", str(gt), "--result", str(traj), "--out", str(ev)],
                       check=True, capture_output=True)
        m = json.loads((ev / "metrics.json").read_text())
        jsonschema.validate(m, json.loads(schema_path.read_text()))
        again = m["sequences"][0]
        for f in ("t_err_pct", "r_err_deg_per_100m", "rpe_t_cm"):
            a, b = again[f], s[run][f]
            assert abs(a - b) <= 1e-6 * max(1.0, abs(b)), f"{name}.{run}.{f}: report {b}, recomputed {a}"
print(f"report ok: {len(report['sequences'])} sequences, total t_err "
      f"{report['total']['odometry']['t_err_pct']:.4f} % -> {report['total']['corrected']['t_err_pct']:.4f} %")

# diagnose: the oracle fed the true errors of every DOF must remove most of the drift (Algorithm 1
# with exact window errors is nearly exact), and every number is finite.
diag = json.loads((out / "diagnosis.json").read_text())
rows = {c["label"]: c for c in diag["corrections"]}
base = rows["odometry, uncorrected"]["t_err_pct"]
oracle = rows["oracle all six"]["t_err_pct"]
assert all(math.isfinite(c["t_err_pct"]) for c in diag["corrections"]), "diagnosis: non-finite drift"
assert oracle < 0.5 * base, f"diagnosis: oracle all six {oracle} % is not well below the odometry's {base} %"
assert abs(base - report["total"]["odometry"]["t_err_pct"]) <= 1e-9 * max(1.0, base), "diagnosis and report disagree"
for dof in ("x", "y", "z", "roll", "pitch", "yaw"):
    assert math.isfinite(diag["xi"][dof]["std"]), f"diagnosis: xi {dof} std not finite"
print(f"diagnosis ok: oracle all six {base:.4f} % -> {oracle:.4f} %")
