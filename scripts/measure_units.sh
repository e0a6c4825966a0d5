#!/usr/bin/env bash
# Measures what one work unit of `debias submit` costs: CPU seconds and peak memory of the
# sequence unit's extract and odometry (per frame) and of one cv fold, each as its own process
# under /usr/bin/time -v, as a scheduler runs them. Prints a markdown table (results/cluster.md).
# Usage: scripts/measure_units.sh [DEBIAS] [THREADS]   (run from the repository root)
set -euo pipefail
debias=${1:-./build/debias}
threads=${2:-2}
tmp=$(mktemp -d /tmp/debias-measure.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

# measure LABEL FRAMES COMMAND...: one table row; FRAMES = 0 for a per-unit figure
measure() {
  local label=$1 frames=$2
  shift 2
  /usr/bin/time -v "$@" 2> "$tmp/time.log" > /dev/null || { tail -20 "$tmp/time.log"; exit 1; }
  /usr/bin/python3 - "$label" "$frames" "$tmp/time.log" <<'PY'
import re, sys
label, frames, log = sys.argv[1], int(sys.argv[2]), open(sys.argv[3]).read()
get = lambda key: re.search(re.escape(key) + r":\s*([\d.:]+)", log).group(1)
cpu = float(get("User time (seconds)")) + float(get("System time (seconds)"))
wall = get("Elapsed (wall clock) time (h:mm:ss or m:ss)")
rss = int(get("Maximum resident set size (kbytes)")) / 1024
per = f"{cpu / frames:.3f}" if frames else "-"
print(f"| {label} | {frames or '-'} | {cpu:.1f} | {per} | {wall} | {rss:.0f} |")
PY
}

echo "| unit | frames | CPU s | CPU s / frame | wall | peak RSS MiB |"
echo "|---|---|---|---|---|---|"
kitti=(jobs/kitti-snippets.yaml --set output="$tmp/kitti" --threads "$threads")
measure "real KITTI 00 (10 frames, full resolution): extract" 10 "$debias" extract "${kitti[@]}" --sequence 00
measure "real KITTI 00: odometry" 10 "$debias" odometry "${kitti[@]}" --sequence 00
smoke=(jobs/smoke.yaml --set output="$tmp/smoke" --threads "$threads")
for s in s00 s01 s02 s03 t00; do
  "$debias" extract "${smoke[@]}" --sequence "$s" 2> /dev/null
done
frames=$(/usr/bin/python3 -c 'import h5py,sys; print(h5py.File(sys.argv[1])["extract"].attrs["frames"])' "$tmp/smoke/store/s00/extract.h5")
rm -rf "$tmp/smoke/store/s00"
measure "smoke s00 (sim, reduced resolution): extract" "$frames" "$debias" extract "${smoke[@]}" --sequence s00
measure "smoke s00: odometry" "$frames" "$debias" odometry "${smoke[@]}" --sequence s00
"$debias" run "${smoke[@]}" --stages odometry,errors 2> /dev/null
for s in s00 s01 s02 s03; do
  measure "smoke: cv fold $s held out (3 DOF, exact GP on 3 training sequences)" 0 "$debias" cv "${smoke[@]}" --fold "$s"
done
measure "smoke: cv merge of the 4 folds" 0 "$debias" cv "${smoke[@]}" --merge
measure "smoke: finish (correct, train, apply, report, diagnose)" 0 "$debias" run "${smoke[@]}"

# At the real job's scale per frame and with its GP settings (vfe, 128 inducing points, 3
# restarts): sim-kitti-short (full-resolution HDL-64E along the KITTI trajectories), 200 frames
# of each of its 11 sequences, so a fold trains on 10 x 190 window rows.
kitti_sim=(jobs/sim-kitti-short.yaml --set output="$tmp/simkitti" --threads "$threads")
for i in $(seq 0 10); do kitti_sim+=(--set "dataset.sim.sequences[$i].max_frames=200"); done
measure "sim-kitti-short 00 (full resolution, 200 frames): extract" 200 "$debias" extract "${kitti_sim[@]}" --sequence 00
measure "sim-kitti-short 00: odometry" 200 "$debias" odometry "${kitti_sim[@]}" --sequence 00
"$debias" run "${kitti_sim[@]}" --stages extract,odometry,errors 2> /dev/null
measure "sim-kitti-short: cv fold 00 held out (3 DOF, vfe m=128, 10 x 190 training rows)" 0 "$debias" cv "${kitti_sim[@]}" --fold 00
