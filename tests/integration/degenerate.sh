#!/usr/bin/env bash
# Odometry on degenerate simulated scenes (tunnel, open field, highway) and a street control:
# no NaN pose, degenerate frames counted as the statistics say (check_degenerate.py); the world
# seed options of the job; a bad world seed is rejected with the key named.
# Usage: degenerate.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2
job="$src/tests/integration/jobs/degenerate.yaml"
out=$(mktemp -d /tmp/debias-degenerate.XXXXXX)
trap 'rm -rf "$out"' EXIT
start=$(date +%s)
"$debias" run "$job" --set output="$out" --stages extract,odometry 2> "$out/run.log" || { tail -40 "$out/run.log"; exit 1; }
echo "degenerate job: $(( $(date +%s) - start )) s"
/usr/bin/python3 "$src/tests/integration/check_degenerate.py" "$out"
if "$debias" run "$job" --set output="$out/bad" --set dataset.sim.world.seed=sometimes --stages extract 2> "$out/bad.log"; then
  echo "a bad world seed was accepted"; exit 1
fi
grep -q "dataset.sim.world.seed: expected shared, per_sequence or a non-negative integer" "$out/bad.log" || { cat "$out/bad.log"; exit 1; }
echo "degenerate: ok"
