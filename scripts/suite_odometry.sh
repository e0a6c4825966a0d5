#!/usr/bin/env bash
# An odometry setting judged over the correction's suite (issue #22): the odometry, errors and
# report stages of every job in jobs/suite/ rerun with the given settings on the extract stores
# that scripts/suite.sh wrote (hard-linked, never modified), and one table of each
# configuration's uncorrected drift against the suite's default odometry. The two paths of
# jobs/bench-odometry-kiss.yaml come from one sensor unit; a change that helps them can hurt
# other units (results/odometry/map-normals.md), so an odometry default is judged here too.
#
#   scripts/suite_odometry.sh NAME key=value ...        # e.g. map-normals stages.odometry.normal_source=map
#   DEBIAS_SUITE_ODOMETRY_OUT=/tmp/so scripts/suite_odometry.sh ...   # stores elsewhere
#
# Needs results/suite/<config>/store/*/extract.h5 and report.md (scripts/suite.sh, about 35 min);
# this takes about 10 minutes on 2 cores. The table: results/odometry/suite/NAME.md.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: scripts/suite_odometry.sh NAME key=value ..." >&2; exit 2; }
name=$1
shift
debias=${DEBIAS_BUILD:-build}/debias
root=${DEBIAS_SUITE_ODOMETRY_OUT:-/tmp/debias-suite-odometry}/$name
mkdir -p results/odometry/suite
for job in jobs/suite/*.yaml; do
  cfg=$(basename "$job" .yaml)
  stores=(results/suite/"$cfg"/store/*/extract.h5)
  [ -e "${stores[0]}" ] || { echo "suite_odometry.sh: no extract stores for $cfg (run scripts/suite.sh)" >&2; exit 1; }
  out=$root/$cfg
  for f in "${stores[@]}"; do
    seq=$(basename "$(dirname "$f")")
    mkdir -p "$out/store/$seq"
    [ -e "$out/store/$seq/extract.h5" ] || ln "$f" "$out/store/$seq/extract.h5"
  done
  sets=(--set "output=$out")
  for kv in "$@"; do sets+=(--set "$kv"); done
  echo "== $cfg: $*" >&2
  "$debias" run "$job" "${sets[@]}" --stages odometry,errors,report > "$out.log" 2>&1 ||
    { echo "suite_odometry.sh: $cfg failed, see $out.log" >&2; exit 1; }
done
"${DEBIAS_PYTHON:-/usr/bin/python3}" - "$root" "$name" "$*" > "results/odometry/suite/$name.md" <<'PY'
import glob, os, re, sys
root, name, settings = sys.argv[1:4]
row = re.compile(r"^\| (\S+) \| (\d+) \| ([\d.]+) \|")
total = re.compile(r"^\| \*\*Total \(all segments\)\*\* \| \d+ \| ([\d.]+) \|")
def drift(path):
    seqs, tot = {}, None
    for line in open(path):
        if m := row.match(line): seqs[m.group(1)] = float(m.group(3))
        if m := total.match(line): tot = float(m.group(1))
    return seqs, tot
print(f"# The odometry with `{settings}` over the correction's suite\n")
print(f"Written by `scripts/suite_odometry.sh {name} {settings}`: each configuration of jobs/suite/ "
      "(its own sensor unit, the suite's extract stores), odometry rerun with these settings; devkit "
      "total t_err of the uncorrected odometry against the suite's default odometry "
      "(results/suite/<config>/report.md).\n")
print("| configuration | default | with the setting | change | sequences better / worse by > 10 % | worst sequence |")
print("|---|---|---|---|---|---|")
better = worse = same = 0
for cfg in sorted(os.path.basename(j)[:-5] for j in glob.glob("jobs/suite/*.yaml")):
    base, bt = drift(f"results/suite/{cfg}/report.md")
    new, nt = drift(f"{root}/{cfg}/report.md")
    ch = {s: new[s] / base[s] - 1 for s in base if s in new and base[s] > 0}
    up = sum(c > 0.1 for c in ch.values()); down = sum(c < -0.1 for c in ch.values())
    ws = max(ch, key=ch.get)
    better += nt < bt; worse += nt > bt; same += nt == bt
    print(f"| `{cfg}` | {bt:.4f} % | {nt:.4f} % | {100 * (nt / bt - 1):+.1f} % | {down} / {up} of {len(ch)} | {ws} {100 * ch[ws]:+.0f} % |")
print(f"\nOf {better + worse + same} configurations: lower total on {better}, higher on {worse}, the same on {same}.")
PY
echo "results/odometry/suite/$name.md" >&2
