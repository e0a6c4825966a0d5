#!/usr/bin/env bash
# SIGTERM (what Slurm sends before SIGKILL on scancel, a time limit or preemption) ends a run
# cleanly at the next extract batch: exit 143 with a message saying so, the stored batches kept,
# and a rerun resumes them and ends identical to a run never interrupted.
# Usage: sigterm.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2
job="$src/tests/integration/jobs/resume.yaml"
out=$(mktemp -d /tmp/debias-sigterm.XXXXXX)
trap 'rm -rf "$out"' EXIT
"$debias" run "$job" --set output="$out/clean" --stages extract,odometry 2> "$out/clean.log"

"$debias" run "$job" --set output="$out/term" --stages extract,odometry 2> "$out/term.log" &
pid=$!
for _ in $(seq 600); do
  ls "$out/term/store/r0/extract.partial/"batch_*.h5 > /dev/null 2>&1 && break
  sleep 0.05
done
kill -TERM "$pid"
set +e
wait "$pid"
rc=$?
set -e
if [ "$rc" -eq 0 ]; then
  echo "note: the extraction finished before the signal was seen"
else
  test "$rc" -eq 143 || { echo "SIGTERM: exit $rc, expected 143"; cat "$out/term.log"; exit 1; }
  grep -q "stopped by SIGTERM at extract r0 frame" "$out/term.log" || { echo "no clean-stop message"; cat "$out/term.log"; exit 1; }
  ls "$out/term/store/r0/extract.partial/"batch_*.h5 > /dev/null || { echo "the stored batches are gone"; exit 1; }
  test ! -f "$out/term/store/r0/extract.h5" || { echo "a stopped extraction was published"; exit 1; }
  "$debias" run "$job" --set output="$out/term" --stages extract,odometry 2> "$out/resumed.log"
  grep -q "(resuming)" "$out/resumed.log" || { echo "the rerun did not resume"; cat "$out/resumed.log"; exit 1; }
fi
/usr/bin/python3 "$src/tests/integration/compare_stores.py" "$out/clean/store/r0/extract.h5" "$out/term/store/r0/extract.h5" \
  --ignore-attr identity --ignore-object extract/stats
cmp "$out/clean/poses/odometry/r0.txt" "$out/term/poses/odometry/r0.txt"
echo "sigterm: the resumed extraction and odometry are identical to the uninterrupted run"
