#!/usr/bin/env bash
# The fault cases of issue #18 on a small simulated KITTI-layout sequence: each expects a clean
# exit code, a message naming the file (or the argument), and earlier results left unchanged.
# results/reliability.md lists the cases with the outcome before and after.
# Cases that need a tmpfs (full disk, read-only folder) are skipped where mount is not allowed.
# Usage: faults.sh DEBIAS SOURCE_DIR DATA_DIR
set -uo pipefail
debias=$1
out=$(mktemp -d /tmp/debias-faults.XXXXXX)
# FAULTS_LOGS=<folder> keeps each case's output there.
cleanup() {
  if [ -n "${FAULTS_LOGS:-}" ]; then mkdir -p "$FAULTS_LOGS" && cp "$out"/logs/*.log "$FAULTS_LOGS"/; fi
  # Every tmpfs this test mounted lies under $out (mounted in subshells, so found in the table).
  awk -v p="$out/" 'index($2, p) == 1 { print $2 }' /proc/mounts | sort -r | while read -r m; do umount "$m"; done
  rm -rf "$out"
}
trap cleanup EXIT
mkdir -p "$out/logs"
passed=0 failed=0 skipped=0

# expect NAME CODE [TEXT...] -- COMMAND...: COMMAND exits with CODE and prints every TEXT.
expect() {
  local name=$1 code=$2 texts=() ok=1 rc
  shift 2
  while [ "$1" != "--" ]; do texts+=("$1"); shift; done
  shift
  "$@" > "$out/logs/$name.log" 2>&1
  rc=$?
  [ "$rc" -eq "$code" ] || { echo "FAIL $name: exit $rc, expected $code"; ok=0; }
  for t in "${texts[@]}"; do
    grep -qF -- "$t" "$out/logs/$name.log" || { echo "FAIL $name: no '$t' in the output"; ok=0; }
  done
  if [ $ok = 1 ]; then
    echo "ok   $name (exit $rc)"
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    tail -n 12 "$out/logs/$name.log" | sed 's/^/     | /'
  fi
}
# same NAME FILE SUM: FILE still has checksum SUM.
same() {
  if [ "$(md5sum < "$2")" = "$3" ]; then
    echo "ok   $1"
    passed=$((passed + 1))
  else
    echo "FAIL $1: $2 changed"
    failed=$((failed + 1))
  fi
}
skip() {
  echo "skip $1: $2"
  skipped=$((skipped + 1))
}
# tmpfs SIZE [OPTIONS]: mounts a fresh tmpfs and prints its folder (fails where mount is not allowed).
tmpfs() {
  local dir
  dir=$(mktemp -d "$out/mnt.XXXXXX")
  mount -t tmpfs -o "size=$1${2:+,$2}" tmpfs "$dir" 2>/dev/null || return 1
  echo "$dir"
}

# --- the data: 16 simulated frames in KITTI layout, and a small job for them ---
"$debias" simulate --path straight --length 15 --speed 10 --out "$out/base" --sequence 00 --sensor hdl32 \
  --azimuth-steps 900 --biases none --threads 2 > "$out/logs/simulate.log" 2>&1 || {
  cat "$out/logs/simulate.log"
  exit 1
}
cat > "$out/job.yaml" <<EOF
name: faults
threads: 2
kappa: 2
dataset: {kind: kitti, root: $out/base, sequences: ["00"]}
stages:
  extract: {batch_frames: 4, range_image_columns: 1024}
  odometry: {max_iterations: 10}
EOF
job=$out/job.yaml
run() { "$debias" run "$job" "$@"; }
# damaged NAME: a copy of the data to damage; prints its root.
damaged() {
  cp -r "$out/base" "$out/$1"
  echo "$out/$1"
}
seq=sequences/00

expect baseline 0 -- run --set output="$out/run" --stages extract,odometry,errors
stage=store/00/odometry.h5  # one stage file of the store
store_sum=$(md5sum < "$out/run/$stage")
poses_sum=$(md5sum < "$out/run/poses/odometry/00.txt")

# --- 1. HDF5 failures ---
mkdir -p "$out/corrupt"
cp -r "$out/run/store" "$out/corrupt/store"
damage() { printf '%0256d' 0 | tr 0 '\0' | dd of="$1" bs=1 seek=2000 conv=notrunc status=none; }
damage "$out/corrupt/$stage"
expect hdf5-corrupt-inspect 2 "corrupt/$stage" "delete it to recompute its stages" -- \
  "$debias" inspect "$out/corrupt/$stage"
expect hdf5-corrupt-run 2 "corrupt/$stage" "delete it to recompute its stages" -- \
  run --set output="$out/corrupt" --stages extract,odometry
rm "$out/corrupt/$stage"  # the advice
expect hdf5-corrupt-deleted 0 -- run --set output="$out/corrupt" --stages extract,odometry
same hdf5-corrupt-recomputed-identical "$out/corrupt/poses/odometry/00.txt" "$poses_sum"
# --force never reads the stage's old file: a damaged one is simply replaced.
damage "$out/corrupt/$stage"
expect hdf5-corrupt-force 0 -- run --set output="$out/corrupt" --stages extract,odometry --force
same hdf5-corrupt-force-identical "$out/corrupt/poses/odometry/00.txt" "$poses_sum"
# A store of the older layout (one file per sequence, a group per stage) is named, with what to do.
mkdir -p "$out/old/store"
/usr/bin/python3 -c "import h5py, sys; h5py.File(sys.argv[1], 'w').create_group('extract')" "$out/old/store/00.h5"
expect store-old-layout 2 "old/store/00.h5' has layout version 1" "delete '$out/old/store'" -- \
  run --set output="$out/old" --stages extract

if probe=$(tmpfs 64k); then
  umount "$probe"
  # A disk that fills at different points of extract and odometry: exit 0 where it fits,
  # else exit 2 saying so; never a crash.
  for size in 96k 400k 1200k 4m; do
    dir=$(tmpfs "$size")
    "$debias" run "$job" --set output="$dir/o" --stages extract,odometry > "$out/logs/disk-full-$size.log" 2>&1
    rc=$?
    if [ $rc -eq 0 ] || { [ $rc -eq 2 ] && grep -q "no space left\|No space left" "$out/logs/disk-full-$size.log"; }; then
      echo "ok   disk-full-$size (exit $rc)"
      passed=$((passed + 1))
    else
      echo "FAIL disk-full-$size: exit $rc"
      tail -n 8 "$out/logs/disk-full-$size.log" | sed 's/^/     | /'
      failed=$((failed + 1))
    fi
  done
  # A full disk while a finished store is rewritten leaves it as it was.
  need=$(($(du -sk "$out/run" | cut -f1) + 512))
  dir=$(tmpfs "${need}k")
  cp -r "$out/run" "$dir/o"
  dd if=/dev/zero of="$dir/fill" bs=4k status=none 2> /dev/null
  expect disk-full-rewrite 2 "no space left" "$dir/o/$stage" -- \
    run --set output="$dir/o" --stages odometry,errors --force
  same disk-full-store-unchanged "$dir/o/$stage" "$store_sum"
  same disk-full-poses-unchanged "$dir/o/poses/odometry/00.txt" "$poses_sum"
  ro=$(tmpfs 1m ro)
  expect output-read-only 2 "$ro/o" "Read-only file system" -- run --set output="$ro/o" --stages extract
else
  skip disk-full "mount is not allowed here"
  skip output-read-only "mount is not allowed here"
fi

# --- 2. plausibility ---
root=$(damaged scaled)
awk 'NR == 5 { for (i = 1; i <= 12; i++) if (i % 4 != 0) $i *= 1.5 } { print }' "$root/poses/00.txt" > "$root/p"
mv "$root/p" "$root/poses/00.txt"
expect pose-rotation-scaled 2 "scaled/poses/00.txt' line 5" "not orthonormal" -- \
  run --set dataset.root="$root" --set output="$out/o-scaled" --stages extract

root=$(damaged jump)
awk 'NR >= 8 { $1 += 95 } { print }' "$root/$seq/times.txt" > "$root/t" && mv "$root/t" "$root/$seq/times.txt"
expect times-jump-warned 0 "jump/$seq/times.txt' frame 7: 95" -- \
  run --set dataset.root="$root" --set output="$out/o-jump" --stages extract

root=$(damaged backwards)
awk 'NR == 6 { $1 -= 1 } { print }' "$root/$seq/times.txt" > "$root/t" && mv "$root/t" "$root/$seq/times.txt"
expect times-not-increasing 2 "backwards/$seq/times.txt' line 6" "does not increase" -- \
  run --set dataset.root="$root" --set output="$out/o-back" --stages extract

for bad in nan zeros inf; do
  root=$(damaged "tr-$bad")
  case $bad in
    nan) tr_line="Tr: nan 0 0 0 0 1 0 0 0 0 1 0" text="non-finite" ;;
    inf) tr_line="Tr: 1 0 0 0 0 inf 0 0 0 0 1 0" text="non-finite" ;;
    zeros) tr_line="Tr: 0 0 0 0 0 0 0 0 0 0 0 0" text="singular" ;;
  esac
  sed -i "s/^Tr:.*/$tr_line/" "$root/$seq/calib.txt"
  expect "calib-tr-$bad" 2 "tr-$bad/$seq/calib.txt'" "$text" -- \
    run --set dataset.root="$root" --set output="$out/o-tr-$bad" --stages extract,odometry,errors
done

root=$(damaged sparse)
: > "$root/$seq/velodyne/000004.bin"
head -c 160 "$out/base/$seq/velodyne/000005.bin" > "$root/$seq/velodyne/000005.bin"
expect scan-empty-warned 0 "sparse/$seq/velodyne/000004.bin' (sequence 00 frame 4) has 0 points" \
  "sparse/$seq/velodyne/000005.bin' (sequence 00 frame 5) has 10 points" -- \
  run --set dataset.root="$root" --set output="$out/o-sparse" --stages extract,odometry

root=$(damaged missing)
rm "$root/$seq/times.txt" "$root/$seq/velodyne/000006.bin"
expect missing-frame-with-gt 2 "missing/poses/00.txt' has 16 poses for 15 scans" "000005 .. 000007" -- \
  run --set dataset.root="$root" --set output="$out/o-missing" --stages extract
mv "$root/poses/00.txt" "$root/gt.txt"
expect missing-frame-no-gt 0 "scans are missing (000005 .. 000007" -- \
  run --set dataset.root="$root" --set output="$out/o-missing2" --stages extract

# --- 3. arguments, checked before any work ---
expect threads-negative 2 "--threads" -- run --set output="$out/o-threads" --threads -3 --stages extract
expect stages-typo 2 "unknown stage 'odometri'" "extract, odometry, errors" -- \
  run --set output="$out/o-typo" --stages extract,odometri
if [ -e "$out/o-typo/store" ]; then
  echo "FAIL stages-typo: extract ran before the typo was rejected"
  failed=$((failed + 1))
fi
expect set-cites-override 2 "--set stages.odometry.max_iterations=-3: stages.odometry.max_iterations" -- \
  run --set output="$out/o-set" --set stages.odometry.max_iterations=-3 --stages extract
touch "$out/afile"
expect output-under-file 2 "output folder '$out/afile/sub'" "cannot be created" -- \
  run --set output="$out/afile/sub" --stages extract
expect kappa-names-sequence 2 "sequence 00 has 16 frames, too few for kappa = 50" -- \
  run --set output="$out/run" --set kappa=50 --stages errors

same store-unchanged-after-all "$out/run/$stage" "$store_sum"
echo "$passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ]
