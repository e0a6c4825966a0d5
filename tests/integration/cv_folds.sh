#!/usr/bin/env bash
# The cv as one unit per fold (`debias cv --fold SEQ`, what `debias submit` gives a scheduler):
# the folds merged (`cv --merge`) are bit-identical to the single-process cv, a merge with a fold
# missing is refused, and the plain cv computes only the folds not yet computed.
# Usage: cv_folds.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2
job="$src/tests/integration/jobs/folds.yaml"
out=$(mktemp -d /tmp/debias-folds.XXXXXX)
trap 'rm -rf "$out"' EXIT
compare() {
  /usr/bin/python3 "$src/tests/integration/compare_stores.py" "$1" "$2" --ignore-attr identity --ignore-attr seconds
}
"$debias" run "$job" --set output="$out/one" --stages extract,odometry,errors 2> "$out/prep.log" || {
  tail -20 "$out/prep.log"; exit 1; }
cp -a "$out/one" "$out/folds"
cp -a "$out/one" "$out/mixed"
"$debias" cv "$job" --set output="$out/one" 2> "$out/one.log" || { tail -20 "$out/one.log"; exit 1; }

# One process per fold, side by side as a scheduler runs them, then the merge.
pids=()
for seq in f0 f1 f2 f3; do
  "$debias" cv "$job" --set output="$out/folds" --fold "$seq" --threads 1 2> "$out/fold-$seq.log" &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || { cat "$out"/fold-*.log | tail -30; exit 1; }; done
for seq in f0 f1 f2 f3; do test -f "$out/folds/store/cv/$seq.h5" || { echo "no fold file for $seq"; exit 1; }; done
"$debias" cv "$job" --set output="$out/folds" --fold f1 2> "$out/fold-again.log"
grep -q "cv fold f1: complete for this job, skipped" "$out/fold-again.log" || { echo "fold rerun recomputed"; exit 1; }
"$debias" cv "$job" --set output="$out/folds" --merge 2> "$out/merge.log" || { cat "$out/merge.log"; exit 1; }
if grep -q "fits" "$out/merge.log"; then echo "the merge fitted"; cat "$out/merge.log"; exit 1; fi
compare "$out/one/store/cv.h5" "$out/folds/store/cv.h5"

# A merge with a fold missing is refused with exit 2; the plain cv computes just that fold.
"$debias" cv "$job" --set output="$out/mixed" --fold f2 2> "$out/mixed-fold.log"
set +e
"$debias" cv "$job" --set output="$out/mixed" --merge 2> "$out/mixed-merge.log"
rc=$?
set -e
test "$rc" -eq 2 || { echo "merge with missing folds: exit $rc, expected 2"; cat "$out/mixed-merge.log"; exit 1; }
grep -q "no complete fold for this job of f0, f1, f3" "$out/mixed-merge.log" || { cat "$out/mixed-merge.log"; exit 1; }
"$debias" cv "$job" --set output="$out/mixed" 2> "$out/mixed.log"
grep -q "cv: 1 of 4 folds from" "$out/mixed.log" || { echo "the plain cv did not take the computed fold"; cat "$out/mixed.log"; exit 1; }
compare "$out/one/store/cv.h5" "$out/mixed/store/cv.h5"

# The rest of the pipeline runs on the merged cv.
"$debias" run "$job" --set output="$out/folds" 2> "$out/rest.log" || { tail -20 "$out/rest.log"; exit 1; }
grep -q "cv: complete for this job, skipped" "$out/rest.log" || { echo "run recomputed the merged cv"; exit 1; }
echo "cv folds: ok"
