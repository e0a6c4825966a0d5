#!/usr/bin/env bash
# Bytes written and wall time of a --force rerun of odometry, errors, correct and apply on an
# output whose stores are complete (results/store-layout.md).
# Usage: measure_store.sh DEBIAS JOB OUTPUT
# Prints one markdown row per stage: stage | MiB written | wall s | store MiB after.
set -euo pipefail
debias=$1 job=$2 out=$3
for stage in odometry errors correct apply; do
  log=$(mktemp)
  /usr/bin/time -v "$debias" "$stage" "$job" --set output="$out" --force 2> "$log" > /dev/null || {
    tail -5 "$log"; exit 1; }
  # File system outputs: 512-byte blocks the process wrote (getrusage ru_oublock).
  blocks=$(awk -F': ' '/File system outputs/ { print $2 }' "$log")
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { print $2 }' "$log")
  secs=$(echo "$wall" | awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; print s }')
  size=$(du -sb "$out/store" | cut -f1)
  printf '| %s | %.1f | %.1f | %.1f |\n' "$stage" "$(echo "$blocks * 512 / 1048576" | bc -l)" "$secs" \
    "$(echo "$size / 1048576" | bc -l)"
  rm -f "$log"
done
