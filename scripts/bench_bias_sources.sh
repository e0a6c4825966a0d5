#!/usr/bin/env bash
# Which bias source of the simulated sensor moves the odometry most (issue #22): runs
# jobs/bench-odometry-bias.yaml (KITTI 07 and 05 paths, 400 frames each, deskewed) with every
# source on, with each source alone at its default size and with none, then tabulates the devkit
# drift per sequence into results/odometry/bias-sources.md.
#   scripts/bench_bias_sources.sh [--set key=value ...]   # extra settings for every run (e.g. odometry)
#   DEBIAS_BIAS_OUT=/tmp/b scripts/bench_bias_sources.sh  # another output root (table: /tmp/b.md)
#   DEBIAS_BIAS_OUT=results/odometry/bias-sources-X scripts/bench_bias_sources.sh --set stages.odometry.KEY=VALUE
set -euo pipefail
cd "$(dirname "$0")/.."
debias=${DEBIAS_BUILD:-build}/debias
root=${DEBIAS_BIAS_OUT:-results/odometry/bias-sources}
job=jobs/bench-odometry-bias.yaml
extra=("$@")
declare -A sources=(
  [all]=""
  [none]="dataset.sim.biases.preset=none"
  [calibration]="dataset.sim.biases.preset=none dataset.sim.biases.calibration.enabled=true"
  [footprint]="dataset.sim.biases.preset=none dataset.sim.biases.footprint.enabled=true"
  [range_walk]="dataset.sim.biases.preset=none dataset.sim.biases.range_walk.enabled=true"
)
for name in none calibration footprint range_walk all; do
  sets=(--set "output=$root/$name")
  for s in ${sources[$name]}; do sets+=(--set "$s"); done
  echo "== $name: ${sources[$name]} ${extra[*]}" >&2
  "$debias" run "$job" "${sets[@]}" "${extra[@]}" --stages extract,odometry,errors,report
done
"${DEBIAS_PYTHON:-/usr/bin/python3}" - "$root" "${extra[*]}" > "$root.md" <<'PY'
import json, sys
root, settings = sys.argv[1], sys.argv[2]
print("# Which bias source moves the odometry most\n")
command = ("scripts/bench_bias_sources.sh " + settings).strip()
print(f"Written by `{command}` from `jobs/bench-odometry-bias.yaml`: the first 400")
print("frames of the KITTI 07 and 05 paths, deskewed scans, each bias source of the simulated HDL-64E")
print("alone at its default size. Devkit t_err (%) and r_err (deg/100 m) of the odometry.\n")
print("| biases | 07 t_err | 05 t_err | 07 r_err | 05 r_err |")
print("|---|---|---|---|---|")
for name in ["none", "calibration", "footprint", "range_walk", "all"]:
    r = json.load(open(f"{root}/{name}/report.json"))
    seqs = {s["name"]: s for s in r["sequences"]}
    def m(q, k):
        return seqs[q]["odometry"][k] if q in seqs else float("nan")
    print(f"| {name} | {m('07','t_err_pct'):.4f} % | {m('05','t_err_pct'):.4f} % | "
          f"{m('07','r_err_deg_per_100m'):.4f} | {m('05','r_err_deg_per_100m'):.4f} |")
PY
echo "table: $root.md" >&2
