#!/usr/bin/env bash
# One writer per output folder: a second run on the same output exits 2 naming the first run's
# pid; with --wait it waits, and the outputs equal a run alone.
# Usage: lock.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2
job="$src/tests/integration/jobs/resume.yaml"
out=$(mktemp -d /tmp/debias-lock.XXXXXX)
trap 'rm -rf "$out"' EXIT
"$debias" run "$job" --set output="$out/alone" --stages extract,odometry 2> "$out/alone.log"
"$debias" run "$job" --set output="$out/shared" --stages extract,odometry 2> "$out/first.log" &
first=$!
for _ in $(seq 100); do [ -s "$out/shared/.lock" ] && break; sleep 0.1; done
rc=0
"$debias" run "$job" --set output="$out/shared" --stages extract,odometry 2> "$out/second.log" || rc=$?
[ "$rc" -eq 2 ] || { echo "FAIL: the second run exited $rc, expected 2"; cat "$out/second.log"; exit 1; }
grep -q "in use by another debias process (pid $first" "$out/second.log" || {
  echo "FAIL: the message does not name pid $first"; cat "$out/second.log"; exit 1; }
echo "ok   second run refused: $(grep -o 'output folder.*pid [0-9]*' "$out/second.log")"
"$debias" run "$job" --set output="$out/shared" --stages extract,odometry --wait 2> "$out/waited.log"
wait "$first"
grep -q "waiting" "$out/waited.log" && echo "ok   --wait waited" || echo "note: the first run ended before --wait started"
/usr/bin/python3 - "$out/alone/store/r0.h5" "$out/shared/store/r0.h5" <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
for name in a["extract/features"]:
    assert np.array_equal(a["extract/features/" + name][:], b["extract/features/" + name][:]), name
assert np.array_equal(a["odometry/poses"][:], b["odometry/poses"][:]), "odometry differs"
print("lock: outputs identical to a run alone")
PY
