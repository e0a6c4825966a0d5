#!/usr/bin/env bash
# The odometry beside KISS-ICP (issue #22): runs jobs/bench-odometry-kiss.yaml (KITTI 07 and 05
# paths, 800 frames each, deskewed, every bias on) with the defaults, with the per-laser
# self-calibration and with map normals, and the ideal sensor with all three; then the whole
# pipeline on the same scans with four more drives of the sensor unit
# (jobs/bench-odometry-kiss-calibrated.yaml); and tabulates the devkit drift into
# results/odometry/kiss-comparison.md. The scans of 07 and 05 are simulated and extracted once
# per sensor; the odometry runs differ in the odometry stage only. About 25 min on 2 cores.
#   scripts/bench_odometry_kiss.sh [--set key=value ...]    # extra settings for every run
#   DEBIAS_KISS_OUT=/tmp/k scripts/bench_odometry_kiss.sh   # another output root (table: /tmp/k.md)
set -euo pipefail
cd "$(dirname "$0")/.."
debias=${DEBIAS_BUILD:-build}/debias
root=${DEBIAS_KISS_OUT:-results/odometry/kiss-comparison}
job=jobs/bench-odometry-kiss.yaml
extra=("$@")
declare -A settings=(
  [all]=""
  [all-calibrated]="stages.odometry.laser_calibration=true"
  [ideal]="dataset.sim.biases.preset=none"
  [ideal-calibrated]="dataset.sim.biases.preset=none stages.odometry.laser_calibration=true"
  [all-map-normals]="stages.odometry.normal_source=map"
  [ideal-map-normals]="dataset.sim.biases.preset=none stages.odometry.normal_source=map"
)
# The calibrated runs start from the scans the plain ones extracted (hard links: the extract
# stage's key does not depend on the odometry settings, so it is current there too). The plain
# run goes first and brings its extract store up to date, so its link replaces an older one.
share_extract() {
  local from=$1 to=$2
  [ -d "$root/$from/store" ] || return 0
  for f in "$root/$from"/store/*/extract.h5; do
    local seq; seq=$(basename "$(dirname "$f")")
    mkdir -p "$root/$to/store/$seq"
    ln -f "$f" "$root/$to/store/$seq/extract.h5"
  done
}
for name in all all-calibrated all-map-normals ideal ideal-calibrated ideal-map-normals; do
  case $name in
    *-calibrated) share_extract "${name%-calibrated}" "$name" ;;
    *-map-normals) share_extract "${name%-map-normals}" "$name" ;;
  esac
  sets=(--set "output=$root/$name")
  for s in ${settings[$name]}; do sets+=(--set "$s"); done
  echo "== $name: ${settings[$name]} ${extra[*]}" >&2
  "$debias" run "$job" "${sets[@]}" "${extra[@]}" --stages extract,odometry,errors,report
done
# The whole pipeline on the same scans (jobs/bench-odometry-kiss-calibrated.yaml): four more
# drives of the sensor unit with ground truth, so that the calibrate stage learns its per-laser
# errors on the drives other than 07 (05) and reruns 07's (05's) odometry with them.
for sensor in all ideal; do
  name=$sensor-pipeline
  share_extract "$sensor" "$name"
  sets=(--set "output=$root/$name")
  [ "$sensor" = ideal ] && sets+=(--set dataset.sim.biases.preset=none)
  echo "== $name: jobs/bench-odometry-kiss-calibrated.yaml ${extra[*]}" >&2
  "$debias" run jobs/bench-odometry-kiss-calibrated.yaml "${sets[@]}" "${extra[@]}"
done
"${DEBIAS_PYTHON:-/usr/bin/python3}" - "$root" "${extra[*]}" > "$root.md" <<'PY'
import json, sys
root, extra = sys.argv[1], sys.argv[2]
command = ("scripts/bench_odometry_kiss.sh " + extra).strip()
print("# The odometry beside KISS-ICP (issue #22)\n")
print(f"Written by `{command}` from `jobs/bench-odometry-kiss.yaml`: the first 800 frames of")
print("the KITTI 07 and 05 paths, the simulated HDL-64E of seed 2026, deskewed scans. Devkit t_err (%)")
print("and r_err (deg/100 m). KISS-ICP v1.2.3 (default config, the 0.205 degree fix off) on the same")
print("scans with every bias on: 0.162 % (07) and 0.171 % (05); ideal sensor 0.062 % / 0.087 %.\n")
print("| sensor | odometry | 07 t_err | 05 t_err | 07 r_err | 05 r_err |")
print("|---|---|---|---|---|---|")
rows = [("all", "every bias", "defaults"), ("all-calibrated", "every bias", "laser_calibration: true"),
        ("all-map-normals", "every bias", "normal_source: map"),
        ("ideal", "ideal", "defaults"), ("ideal-calibrated", "ideal", "laser_calibration: true"),
        ("ideal-map-normals", "ideal", "normal_source: map")]
rows += [("all-pipeline", "every bias", "defaults, the whole pipeline (calibrate and correct stages, trained on the unit's other drives)"),
         ("ideal-pipeline", "ideal", "defaults, the whole pipeline (the same)")]
for name, sensor, odometry in rows:
    r = json.load(open(f"{root}/{name}/report.json"))
    seqs = {s["name"]: s for s in r["sequences"]}
    result = "corrected" if name.endswith("-pipeline") else "odometry"
    def m(q, k):
        return seqs[q][result][k] if q in seqs else float("nan")
    print(f"| {sensor} | {odometry} | {m('07','t_err_pct'):.4f} % | {m('05','t_err_pct'):.4f} % | "
          f"{m('07','r_err_deg_per_100m'):.4f} | {m('05','r_err_deg_per_100m'):.4f} |")
PY
cat >> "$root.md" <<'TXT'

The pipeline rows are each drive's final trajectory (`poses/corrected/`) of
`jobs/bench-odometry-kiss-calibrated.yaml`: the same scans of 07 and 05 and four more drives of the
same sensor unit with ground truth (the first 800 frames of the 00, 02, 08 and 09 paths), leave one
sequence out. The per-laser calibration that reruns 07's odometry is learned at the true poses of
the other five drives, and the correct stage's choice for 07 is made on their nested runs: 07's
ground truth is read only to score it. KISS-ICP has no such stage; the rows above it are the
odometry alone.
TXT
echo "table: $root.md" >&2
