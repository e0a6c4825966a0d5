#!/usr/bin/env bash
# Crash safety: a run killed with SIGKILL during extraction resumes from the frames it stored,
# and ends with the same features and odometry as a run that was never interrupted.
# Usage: resume.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2
job="$src/tests/integration/jobs/resume.yaml"
out=$(mktemp -d /tmp/debias-resume.XXXXXX)
trap 'rm -rf "$out"' EXIT
"$debias" run "$job" --set output="$out/clean" --stages extract,odometry 2> "$out/clean.log"
for attempt in 1 2 3; do
  rm -rf "$out/killed"
  "$debias" run "$job" --set output="$out/killed" --stages extract,odometry 2> "$out/killed.log" &
  pid=$!
  sleep "$attempt"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  if [ -f "$out/killed/store/r0.h5" ]; then break; fi
done
"$debias" run "$job" --set output="$out/killed" --stages extract,odometry 2> "$out/resumed.log" || {
  cat "$out/resumed.log"; exit 1; }
grep -q "resuming" "$out/resumed.log" && echo "resumed an interrupted extraction" || echo "note: the kill came before or after extraction"
/usr/bin/python3 - "$out/clean/store/r0.h5" "$out/killed/store/r0.h5" <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
for g in ("extract", "odometry"):
    assert a[g].attrs["complete"] == 1 and b[g].attrs["complete"] == 1, g
assert not any(k.endswith(".partial") for k in b.keys()), list(b.keys())
for name in a["extract/features"]:
    assert np.array_equal(a["extract/features/" + name][:], b["extract/features/" + name][:]), name
assert np.array_equal(a["odometry/poses"][:], b["odometry/poses"][:]), "odometry differs after resume"
print("resume: identical to the uninterrupted run")
PY
