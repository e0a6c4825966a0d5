#!/usr/bin/env bash
# Runs the simulator benchmarks and writes results/sim/{bench_sim_frame.json,summary.md}.
# Usage: scripts/bench_sim.sh [build-dir]   (default: build)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
out="$root/results/sim"
mkdir -p "$out"
"$build/bench/bench_sim_frame" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/bench_sim_frame.json" --benchmark_out_format=json
python3 - "$out/bench_sim_frame.json" "$out/summary.md" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
ctx = d["context"]
lines = ["# sim benchmark (medians of 3 repetitions)", "",
         f"Host: {ctx.get('num_cpus')} CPUs @ {ctx.get('mhz_per_cpu')} MHz, {ctx.get('date')}; "
         "full-resolution HDL-64E (64 x 2000 beams) along KITTI 04; other jobs may share the machine.",
         f"Load average when run: {open('/proc/loadavg').read().split()[:3]}. The wall clock counts the other jobs' load;",
         "CPU s / frame (getrusage over all threads) does not, and 2 / CPU s is the rate two idle cores would give.", "",
         "| benchmark | mode | wall ms / frame | frames/s (wall) | CPU s / frame (all threads) | frames/s on 2 idle cores (2 / CPU s) | points/frame |", "|---|---|---|---|---|---|---|"]
for b in d["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    fps = b.get("frames_per_s", "")
    cpu = b.get("cpu_s_per_frame")
    lines.append(f"| {b['run_name']} | {b.get('label','')} | {b['real_time']:.1f} | "
                 f"{fps if fps == '' else f'{fps:.1f}'} | {'' if cpu is None else f'{cpu:.4f}'} | "
                 f"{'' if cpu is None else f'{2.0 / cpu:.1f}'} | {b.get('points_per_frame', 0):.0f} |")
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
