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
# The sequence without ground truth is corrected by the trained model (train/apply).
applied="$out/poses/applied/t00.txt"
test -s "$applied" || { echo "no $applied"; exit 1; }
test "$(wc -l < "$applied")" -eq "$(wc -l < "$out/poses/odometry/t00.txt")" || { echo "$applied: wrong length"; exit 1; }
if grep -qiE "nan|inf" "$applied"; then echo "$applied: non-finite pose"; exit 1; fi
# A rerun finds every stage complete for the same job hash.
"$debias" run "$src/jobs/smoke.yaml" --set output="$out" 2> "$out/rerun.log"
for stage in extract odometry; do
  grep -q "$stage s00: complete for this job, skipped" "$out/rerun.log" || { echo "rerun recomputed $stage"; cat "$out/rerun.log"; exit 1; }
done
grep -q "cv: complete for this job, skipped" "$out/rerun.log" || { echo "rerun recomputed cv"; exit 1; }
# schemas/store.md promises software_version on every file's root, model.h5 included.
/usr/bin/python3 -c "import h5py, sys; sys.exit('software_version' not in h5py.File(sys.argv[1], 'r').attrs)" \
  "$out/model.h5" || { echo "model.h5 has no software_version"; exit 1; }
# The report's Time section does not wait for a cv: without store/cv.h5 it still shows extract and
# odometry, only the cv row is left out.
rm "$out/store/cv.h5"
"$debias" report "$src/jobs/smoke.yaml" --set output="$out" --force 2> "$out/report.log" || { cat "$out/report.log"; exit 1; }
grep -q "^## Time" "$out/report.md" || { echo "report without a cv has no Time section"; exit 1; }
if grep -q "cv (wall)" "$out/report.md"; then echo "report without a cv shows a cv time"; exit 1; fi
echo "smoke: ok"
