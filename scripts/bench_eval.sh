#!/usr/bin/env bash
# Runs the eval benchmark and scores the published reference trajectories with `debias evaluate`.
# Writes results/eval/{bench_eval_metric.json,summary.md,reference-trajectories.md} and the
# reports and plots of the reference runs under results/eval/reference/.
# Usage: scripts/bench_eval.sh [build-dir]   (default: build)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
cd "$root"  # relative paths, so the committed reports do not name this machine's folders
data="../shared/data"
out="results/eval"
mkdir -p "$out"

"$build/bench/bench_eval_metric" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/bench_eval_metric.json" --benchmark_out_format=json
python3 - "$out/bench_eval_metric.json" "$out/summary.md" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
ctx = d["context"]
lines = ["# eval benchmark (medians of 5 repetitions)", "",
         f"Host: {ctx.get('num_cpus')} CPUs @ {ctx.get('mhz_per_cpu')} MHz, {ctx.get('date')}; single thread; "
         "other jobs may share the machine (wall time then exceeds CPU time).", "",
         "KITTI metric (devkit definition, plus one-frame RPE) of all of kitti-gt (00..10, 23,201 poses, 14,567 "
         "segments) against a copy with a constant per-frame bias. Target: well under 2 s.", "",
         "| benchmark | wall ms | CPU ms | poses | pooled t_err (%) |", "|---|---:|---:|---:|---:|"]
for b in d["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    t = b.get("t_err_pct")
    lines.append(f"| {b['run_name'].split('/')[0]} | {b['real_time']:.1f} | {b['cpu_time']:.1f} | "
                 f"{b.get('poses', 0):.0f} | {'' if t is None else f'{t:.4f}'} |")
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY

# The published reference trajectories, scored by `debias evaluate` (what a user would run).
ref="$data/reference-trajectories"
rm -rf "$out/reference"
mkdir -p "$out/reference"
declare -A gt=([06]="$ref/ground_truth_pose_06.txt" [01]="$ref/ground_truth_pose_01.txt" [09]="$data/kitti-gt/poses/09.txt")
for s in 06 01 09; do
  mkdir -p "$out/reference/$s"
  "$build/debias" evaluate --gt "${gt[$s]}" --result "$ref/data_${s}_pred.txt" --name "$s" \
    --out "$out/reference/$s" > "$out/reference/$s/table.txt"
done
python3 - "$out" "$ref" <<'PY'
import json, re, sys
out, ref = sys.argv[1], sys.argv[2]
gt_of = {"06": "reference-trajectories/ground_truth_pose_06.txt", "01": "reference-trajectories/ground_truth_pose_01.txt",
         "09": "kitti-gt/poses/09.txt"}
lines = ["# Published reference trajectories, scored by debias", "",
         "Written by `scripts/bench_eval.sh` (runs `debias evaluate --gt GT --result data_NN_pred.txt --out "
         "results/eval/reference/NN`). Published values: `../shared/data/reference-trajectories/data_NN_eval_NN_stats.txt` "
         "(t_err in % and r_err in deg/m, printed with 4 decimals by the reference tool). The reference ground "
         "truth of 01 and 06 is in a lidar-like frame (x forward); it is scored as given, as the published tool did.", "",
         "| seq | ground truth | frames | segments | published t_err (%) | debias t_err (%) | published r_err (deg/m) | "
         "debias r_err (deg/m) | debias r_err (deg/100 m) | RPE₁ t (cm) | RPE₁ r (deg) |",
         "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
for s in ["06", "01", "09"]:
    stats = open(f"{ref}/data_{s}_eval_{s}_stats.txt").read()
    pt = float(re.search(r"translation RMSE \(%\):\s*([0-9.]+)", stats).group(1))
    pr = float(re.search(r"rotation error \(deg/m\):\s*([0-9.]+)", stats).group(1))
    m = json.load(open(f"{out}/reference/{s}/metrics.json"))["sequences"][0]
    ok_t = "✓" if abs(m["t_err_pct"] - pt) <= 5e-5 else "✗"
    ok_r = "✓" if abs(m["r_err_deg_per_100m"] / 100 - pr) <= 5e-5 else "✗"
    lines.append(f"| {s} | `{gt_of[s]}` | {m['frames']} | {m['segments']} | {pt:.4f} | {m['t_err_pct']:.6f} {ok_t} | "
                 f"{pr:.4f} | {m['r_err_deg_per_100m']/100:.6f} {ok_r} | {m['r_err_deg_per_100m']:.4f} | "
                 f"{m['rpe_t_cm']:.3f} | {m['rpe_r_deg']:.4f} |")
lines += ["", "✓: agrees with the published value to its last printed digit (|difference| ≤ 0.00005).",
          "Reports and plots: `reference/NN/{metrics.json,metrics.md,trajectory_NN.svg,segment_errors.svg}`."]
open(f"{out}/reference-trajectories.md", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
