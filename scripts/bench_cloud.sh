#!/usr/bin/env bash
# Runs the cloud benchmarks and the snippets report; writes into results/cloud/.
#   scripts/bench_cloud.sh [build-dir]      (default: build)
# Builds only the two programs it needs.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
out="$root/results/cloud"
mkdir -p "$out"
ninja -C "$build" bench_cloud_extract bench_cloud_report >/dev/null

"$build/bench/bench_cloud_report" "$out/snippets.md"

"$build/bench/bench_cloud_extract" --benchmark_repetitions=5 --benchmark_report_aggregates_only=false \
  --benchmark_out="$out/bench_cloud_extract.json" --benchmark_out_format=json >/dev/null

python3 - "$out/bench_cloud_extract.json" "$out/bench.md" <<'PY'
import json, statistics, sys
data = json.load(open(sys.argv[1]))
ctx = data["context"]
runs = {}
for b in data["benchmarks"]:
    if b.get("run_type") != "iteration":
        continue
    runs.setdefault(b["run_name"], []).append(b)
def med(rs, key):
    return statistics.median(r[key] for r in rs if key in r)
lines = ["# cloud benchmarks (bench/cloud_extract.cpp)", "",
         f"Host: {ctx.get('num_cpus')} CPUs at {ctx.get('mhz_per_cpu')} MHz, load average at start "
         f"{', '.join(f'{x:.1f}' for x in ctx.get('load_avg', []))} (the machine is shared; wall-clock rates "
         "fall with the load, CPU per frame much less).", "",
         "Data: the 60 real KITTI snippet frames (00-05 x 10, ~123k points each), auto thresholds (5 %).",
         "Medians of 5 repetitions.", "",
         "| benchmark | wall ms | CPU ms (main thread) | frames/s (wall) | CPU ms / frame (all threads) | peak RSS MB |",
         "|---|---:|---:|---:|---:|---:|"]
for name, rs in runs.items():
    fps = med(rs, "frames_per_s") if "frames_per_s" in rs[0] else None
    cpf = med(rs, "cpu_ms_per_frame") if "cpu_ms_per_frame" in rs[0] else None
    rss = med(rs, "peak_rss_MB") if "peak_rss_MB" in rs[0] else None
    unit = rs[0]["time_unit"]
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[unit]
    fmt = lambda v, p=1: "" if v is None else f"{v:.{p}f}"
    lines.append(f"| {name} | {med(rs, 'real_time') * scale:.3f} | {med(rs, 'cpu_time') * scale:.3f} | "
                 f"{fmt(fps)} | {fmt(cpf, 2)} | {fmt(rss)} |")
lines += ["", "BM_ReadKeypointsFeatures/N: read + keypoints + all registered features for the 60 frames, "
          "one TBB task per frame in an arena of N threads. Idle-core rate = N * 1000 / (CPU ms / frame).",
          "BM_Read, BM_Keypoints, BM_Features: one stage, one frame, one thread "
          "(BM_KeypointsKdTree: the exact k-d tree neighbour search, for comparison)."]
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
PY
echo "wrote $out/snippets.md, $out/bench.md, $out/bench_cloud_extract.json"
