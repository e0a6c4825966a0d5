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

# A work unit (one sequence's stages, one cv fold) holds the folder's lock shared and its own
# exclusively: the same unit again and a whole run are refused, naming who holds the lock.
"$debias" run "$job" --set output="$out/units" --stages extract,odometry --sequence r0 2> "$out/unit.log" &
unit=$!
for _ in $(seq 100); do [ -s "$out/units/.locks/sequence-r0.lock" ] && break; sleep 0.1; done
rc=0
"$debias" run "$job" --set output="$out/units" --stages extract --sequence r0 2> "$out/unit2.log" || rc=$?
[ "$rc" -eq 2 ] && grep -q "unit sequence-r0 of output folder .* in use by another debias process (pid $unit" "$out/unit2.log" || {
  echo "FAIL: the same unit twice: exit $rc"; cat "$out/unit2.log"; exit 1; }
rc=0
"$debias" run "$job" --set output="$out/units" --stages extract,odometry 2> "$out/whole.log" || rc=$?
[ "$rc" -eq 2 ] && grep -q "in use by debias work units" "$out/whole.log" || {
  echo "FAIL: a whole run beside a unit: exit $rc"; cat "$out/whole.log"; exit 1; }
wait "$unit"
echo "ok   a unit excludes the same unit and a whole run"
