#!/usr/bin/env bash
# Runs the odometry benchmarks and writes results/odometry/{odometry_kitti.json,snippets.md} (results/odometry/summary.md is the hand-written record).
# Usage: scripts/bench_odometry.sh [build-dir]   (default: build)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
out="$root/results/odometry"
mkdir -p "$out"
ninja -C "$build" bench_odometry_kitti >/dev/null
"$build/bench/bench_odometry_kitti" --benchmark_repetitions=3 \
  --benchmark_out="$out/odometry_kitti.json" --benchmark_out_format=json >/dev/null
python3 - "$out/odometry_kitti.json" "$out/snippets.md" <<'PY'
import json, re, sys
data = json.load(open(sys.argv[1]))
rows = [b for b in data["benchmarks"] if b.get("aggregate_name") == "median"]
ctx = data["context"]
with open(sys.argv[2], "w") as f:
    f.write("# Odometry on the KITTI snippets 00..05 (10 frames each)\n\n")
    f.write(f"Machine: {ctx.get('num_cpus')} CPUs at {ctx.get('mhz_per_cpu')} MHz, load average "
            f"{ctx.get('load_avg')}; written by scripts/bench_odometry.sh on {ctx.get('date')}.\n\n")
    f.write("Keypoints: cloud::extract_keypoints, 5 % of the points (thresholds per sequence) plus up to 1000 ground samples "
            "(the pipeline default; DEBIAS_BENCH_GROUND_KEYPOINTS=0 for the paper's keypoints only). "
            "Per-frame relative error vs ground truth (kappa = 1), mean over frames 1..9. "
            "One thread. frames/s on wall time and on the registering thread's CPU time "
            "(the machine is shared; CPU time is the fair figure). Medians of 3 repetitions.\n\n")
    f.write("| benchmark | trans err (cm) | rot err (deg) | frames/s (CPU) | frames/s (wall) | iterations | keypoints | fallbacks |\n")
    f.write("|---|---|---|---|---|---|---|---|\n")
    for b in rows:
        name = re.sub(r"/iterations:\d+", "", b["run_name"])
        f.write(f"| {name} | {b['trans_err_cm']:.2f} | {b['rot_err_deg']:.3f} | "
                f"{b['frames_per_cpu_s']:.1f} | {b['frames_per_s']:.1f} | {b['iterations']:.1f} | "
                f"{b['keypoints']:.0f} | {b['fallbacks']:.0f} |\n")
    def mean_of(prefix, key, seqs):
        vals = [b[key] for b in rows for s in seqs if b["run_name"].startswith(f"{prefix}/seq:{s}/")]
        return sum(vals) / len(vals) if len(vals) == len(seqs) else float("nan")
    f.write("\nMeans over snippets (cm / deg):\n\n| estimator | 00..05 | 01..05 |\n|---|---|---|\n")
    for label, prefix in (("debias (Gauss-Newton)", "BM_OdometryKitti"), ("PCL GICP, frame to frame", "BM_PclGicpKitti")):
        f.write(f"| {label} | {mean_of(prefix, 'trans_err_cm', range(6)):.2f} / {mean_of(prefix, 'rot_err_deg', range(6)):.3f} | "
                f"{mean_of(prefix, 'trans_err_cm', range(1, 6)):.2f} / {mean_of(prefix, 'rot_err_deg', range(1, 6)):.3f} |\n")
    f.write("\nTargets: <= 3 cm, <= 0.1 deg, >= 40 frames/s on one thread. ceres:0 is the "
            "hand-written Gauss-Newton, ceres:1 the Ceres solver on the same cost. BM_PclGicpKitti is "
            "PCL's Generalized-ICP on the same scans (0.3 m voxel grid, scan to previous scan, "
            "an independent peer; slow by design, 100 iterations to 1e-8). The ground truth of "
            "snippet 00 is a constant-velocity fill (`scripts/check_ground_truth.py`: its 10 "
            "relative motions agree to 0.0002 deg, measured ground truth changes by 0.08-0.18 deg "
            "a frame); both estimators find the car accelerating there, so 01..05 is the "
            "comparison against measured ground truth.\n")
PY
cat "$out/snippets.md"
