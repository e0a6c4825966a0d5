#!/usr/bin/env bash
# Runs the map benchmarks and writes results/map/{bench_map_build.json,bench.md}.
# Usage: scripts/bench_map.sh [build-dir]   (default: build). DEBIAS_BENCH_MAP_FRAMES sets the
# length of the simulated drive (default 400 frames, 1 m apart).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
out="$root/results/map"
mkdir -p "$out"
load="$(cut -d' ' -f1-3 /proc/loadavg)"
# OctoMap prints " done." after each .bt it writes; keep stdout for the table.
"$build/bench/bench_map_build" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/bench_map_build.json" --benchmark_out_format=json \
  --benchmark_filter='Insert|Entropy'
"$build/bench/bench_map_build" --benchmark_filter='LongSimulatedDrive' \
  --benchmark_out="$out/bench_map_long_drive.json" --benchmark_out_format=json
/usr/bin/python3 - "$out" "$load" <<'PY'
import json, sys
out, load = sys.argv[1], sys.argv[2]
d = json.load(open(f"{out}/bench_map_build.json"))
ctx = d["context"]
L = ["# map benchmark", "",
     f"Host: {ctx.get('num_cpus')} CPUs @ {ctx.get('mhz_per_cpu')} MHz, {ctx.get('date')}; load average before the run: {load} "
     "(other jobs share the 2 cores, so wall times are pessimistic; CPU s counts this process only).", "",
     "## One KITTI scan (00/000000, 124,668 returns) into an empty octree (medians of 3 repetitions)", "",
     "| resolution | max range | threads | wall ms / scan | CPU s / scan | occupied voxels | tree MB |", "|---|---|---|---|---|---|---|"]
for b in d["benchmarks"]:
    if b.get("aggregate_name") != "median" or "Insert" not in b["run_name"]:
        continue
    parts = dict(p.split(":") for p in b["run_name"].split("/")[1:] if ":" in p)
    L.append(f"| {int(parts['res_cm'])/100:.2f} m | {parts['range_m']} m | {parts['threads']} | {b['real_time']:.0f} | "
             f"{b['cpu_s_per_scan']:.3f} | {b['occupied_voxels']:.0f} | {b['tree_MB']:.1f} |")
for b in d["benchmarks"]:
    if b.get("aggregate_name") == "median" and "Entropy" in b["run_name"]:
        L += ["", f"Mean map entropy of that scan (r = 0.3 m, {b['points']:.0f} points, {b['queries_used']:.0f} queries used, "
              f"{b['mean_neighbours']:.0f} neighbours on average): {b['real_time']:.0f} ms wall on 2 threads."]
g = json.load(open(f"{out}/bench_map_long_drive.json"))["benchmarks"][0]
n = int(g["frames"])
L += ["", f"## Long simulated drive: {n} frames, 1 m apart (kHills path), HDL-64E at 1000 azimuth steps "
      f"({g['points_per_frame']:.0f} returns a frame), 0.2 m / 40 m, 2 threads", "",
      "| figure | value |", "|---|---|",
      f"| map wall s / frame (simulation excluded) | {g['map_s_per_frame']:.3f} |",
      f"| map CPU s / frame | {g['map_cpu_s_per_frame']:.3f} |",
      f"| occupied voxels | {g['occupied_voxels']:.0f} |", f"| leaves (pruned tree) | {g['leaves']:.0f} |",
      f"| multi-view fraction (ground truth poses) | {g['multi_view_fraction']:.3f} |",
      f"| entropy cloud (every 20th return) | {g['entropy_cloud_points']:.0f} points, {g['entropy_s']:.1f} s, MME {g['mean_map_entropy']:.3f} |",
      f"| octree memory (OcTree::memoryUsage) | {g['tree_MB']:.1f} MB |",
      f"| resident memory at the end / of which the simulated world | {g['rss_MB_now']:.0f} MB / {g['rss_MB_world']:.0f} MB |",
      f"| peak RSS of the process | {g['peak_rss_MB']:.0f} MB |", "",
      "Octree memory as the drive grows:", "", "| frames | tree MB | MB per 100 frames |", "|---|---|---|"]
marks = sorted((int(k.split("_")[-1]), v) for k, v in g.items() if k.startswith("tree_MB_at_"))
for f, v in marks:
    L.append(f"| {f} | {v:.1f} | {100 * v / f:.2f} |")
if marks:
    f, v = marks[-1]
    L += ["", f"Memory grows with the distance driven (new surface and free space), not with the frames: a KITTI "
          f"sequence of 4541 frames (00, ~3.7 km, ~0.8 m a frame) would hold about {v / f * 3700:.0f} MB of octree "
          "at this rate (linear extrapolation; revisited places add nothing), plus the per-voxel hit counts "
          "(~40 bytes an occupied voxel) and one batch of scans.",
          "", "Beyond the octree, the resident memory holds the simulated world, the per-voxel hit counts, the "
          "entropy cloud (12 bytes a point), the 'seen in this scan' bitmap (8 MB at 0.2 m / 40 m) and freed but "
          "unreturned heap. The two-thread and one-thread rows of the KITTI scan are close: the ray tracing is "
          "parallel, the octree updates (about half of the time) are serial, as in OctoMap."]
open(f"{out}/bench.md", "w").write("\n".join(L) + "\n")
print("\n".join(L))
PY
