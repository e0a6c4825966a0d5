#!/usr/bin/env bash
# The smoke job end to end: every stage, then the report is checked field by field and its
# metric recomputed from the written trajectories; a second run must skip every stage.
# Usage: smoke.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2
out=$(mktemp -d /tmp/debias-smoke.XXXXXX)
trap 'rm -rf "$out"' EXIT
start=$(date +%s)
"$debias" run "$src/jobs/smoke.yaml" --set output="$out" 2> "$out/run.log" || { tail -40 "$out/run.log"; exit 1; }
echo "smoke job: $(( $(date +%s) - start )) s"
/usr/bin/python3 "$src/tests/integration/check_report.py" "$debias" "$out"
# A rerun finds every stage complete for the same job hash.
"$debias" run "$src/jobs/smoke.yaml" --set output="$out" 2> "$out/rerun.log"
for stage in extract odometry; do
  grep -q "$stage s00: complete for this job, skipped" "$out/rerun.log" || { echo "rerun recomputed $stage"; cat "$out/rerun.log"; exit 1; }
done
grep -q "cv: complete for this job, skipped" "$out/rerun.log" || { echo "rerun recomputed cv"; exit 1; }
echo "smoke: ok"
