#!/usr/bin/env bash
# Raw scans through stops, creeping, a reverse and a turn on the spot (issue #22): every frame's
# motion within 6 cm and 0.15 degrees of the truth (check_stops.py; the step at the end of the turn
# leaves 4 cm on one frame). Without the basin retry (stages.odometry.basin_retry_ratio=0) the turn
# on the spot is missed, and without the re-solve of a velocity step
# (stages.odometry.velocity_step_cost_ratio=0) the frame where the turn stops at once is 12 cm off:
# the same check must fail both times, so the test shows it can.
# Usage: stops.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2
job="$src/tests/integration/jobs/stops.yaml"
out=$(mktemp -d /tmp/debias-stops.XXXXXX)
trap 'rm -rf "$out"' EXIT
start=$(date +%s)
"$debias" run "$job" --set output="$out" --stages extract,odometry,errors,report 2> "$out/run.log" || { tail -40 "$out/run.log"; exit 1; }
echo "stops job: $(( $(date +%s) - start )) s"
/usr/bin/python3 "$src/tests/integration/check_stops.py" "$out" s00 6 0.15
grep -q "solved again from the wide gate: " "$out/run.log" || { echo "no frame was solved again from the wide gate"; exit 1; }
"$debias" run "$job" --set output="$out" --set stages.odometry.basin_retry_ratio=0 --stages odometry,report \
  2> "$out/off.log" || { tail -40 "$out/off.log"; exit 1; }
/usr/bin/python3 "$src/tests/integration/check_stops.py" "$out" s00 6 0.15 --expect-failure
grep -q "deskew velocity solved with the pose" "$out/run.log" || { echo "no velocity step was solved again"; exit 1; }
"$debias" run "$job" --set output="$out" --set stages.odometry.velocity_step_cost_ratio=0 --stages odometry,report \
  2> "$out/step.log" || { tail -40 "$out/step.log"; exit 1; }
/usr/bin/python3 "$src/tests/integration/check_stops.py" "$out" s00 6 0.15 --expect-failure
echo "stops: ok"
