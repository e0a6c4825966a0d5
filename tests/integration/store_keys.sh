#!/usr/bin/env bash
# Skip keys cover the inputs' identity: an unchanged rerun does no work; after one scan of
# sequence 01 changes, exactly the stages that depend on it recompute; --force on a stage
# invalidates the stages after it; ten --force reruns leave the store no larger than one.
# Usage: store_keys.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1
out=$(mktemp -d /tmp/debias-keys.XXXXXX)
trap 'rm -rf "$out"' EXIT
for s in 00 01 02; do
  "$debias" simulate --path straight --length 12 --speed 10 --out "$out/data" --sequence $s --sensor hdl32 \
    --azimuth-steps 900 --biases none --threads 2 > "$out/simulate.log" 2>&1
done
cat > "$out/job.yaml" <<YAML
name: keys
threads: 2
kappa: 2
dataset: {kind: kitti, root: $out/data, sequences: ["00", "01", "02"]}
stages:
  extract: {batch_frames: 4, range_image_columns: 1024}
  odometry: {max_iterations: 10}
  cv: {gp: {method: exact, restarts: 1, max_iterations: 20}}
YAML
run() { "$debias" run "$out/job.yaml" --set output="$out/o" "$@"; }
# computed LOG: the "<stage> <seq>" (or "<stage>") lines that did work, sorted.
computed() {
  grep -oE "(extract|odometry|errors|correct) [0-9]{2}: complete for this job, skipped|(cv|report|diagnose): complete for this job, skipped" "$1" |
    sed 's/: complete.*//' | sort > "$1.skipped"
  printf '%s\n' "extract 00" "extract 01" "extract 02" "odometry 00" "odometry 01" "odometry 02" "errors 00" \
    "errors 01" "errors 02" cv "correct 00" "correct 01" "correct 02" report diagnose | sort | comm -23 - "$1.skipped"
}
expect() {  # expect NAME LOG WANTED...
  local name=$1 log=$2
  shift 2
  local got want
  got=$(computed "$log" | tr '\n' ' ')
  want=$(for w in "$@"; do echo "$w"; done | sort | tr '\n' ' ')
  [ "$got" = "$want" ] || { echo "FAIL $name: recomputed [$got], expected [$want]"; exit 1; }
  echo "ok   $name: recomputed [$got]"
}
run 2> "$out/first.log" || { tail -30 "$out/first.log"; exit 1; }
start=$(date +%s)
run 2> "$out/second.log"
expect unchanged-rerun-does-nothing "$out/second.log"
echo "     (second run: $(($(date +%s) - start)) s)"

touch "$out/data/sequences/01/velodyne/000003.bin"
run 2> "$out/touched.log"
expect touched-scan "$out/touched.log" "extract 01" "odometry 01" "errors 01" cv "correct 00" "correct 01" \
  "correct 02" report diagnose

run --stages odometry --sequence 02 --force 2> "$out/force.log"
run 2> "$out/after-force.log"
expect force-invalidates-later "$out/after-force.log" "errors 02" cv "correct 00" "correct 01" "correct 02" report \
  diagnose

# The entry point reaches every stage file.
/usr/bin/python3 - "$out/o/store" <<'PY'
import sys, h5py
f = h5py.File(sys.argv[1] + "/01.h5", "r")
assert f.attrs["layout_version"] == 2
for g in ("extract", "odometry", "errors", "corrected"):
    assert f[g].attrs["complete"] == 1, g
assert f["odometry/poses"].shape[1:] == (4, 4)
print("store/01.h5 links", sorted(f.keys()))
PY
"$debias" inspect "$out/o/store/01.h5" | grep -q "odometry/  -> 01/odometry.h5:/odometry"

size_of() { du -sb "$out/o/store" | cut -f1; }
run --stages odometry,errors --force 2> /dev/null
one=$(size_of)
for i in 1 2 3 4 5 6 7 8 9 10; do run --stages odometry,errors --force 2> /dev/null; done
ten=$(size_of)
[ "$ten" -le "$one" ] || { echo "FAIL store grew over ten --force reruns: $one -> $ten bytes"; exit 1; }
echo "ok   ten --force reruns: store $one -> $ten bytes"
echo "store_keys: ok"
