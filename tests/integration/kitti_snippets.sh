#!/usr/bin/env bash
# The real KITTI snippets end to end through extract, odometry, errors and report: the report
# must flag snippet 00's ground truth as a constant-velocity fill (frames 0..9) and nothing else,
# and the odometry must follow the measured ground truth of 01..05 to a few centimetres a frame.
# Usage: kitti_snippets.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2 data=$3
if [ ! -d "$data/kitti-snippets" ]; then
  echo "skipped: shared test data $data/kitti-snippets is absent (configure with -DDEBIAS_SHARED_DATA=<folder>)"
  exit 77
fi
out=$(mktemp -d /tmp/debias-kitti.XXXXXX)
trap 'rm -rf "$out"' EXIT
"$debias" run "$src/jobs/kitti-snippets.yaml" --set output="$out" --set dataset.root="$data/kitti-snippets" \
  --stages extract,odometry,errors,report 2> "$out/run.log" || { tail -40 "$out/run.log"; exit 1; }
grep -q "repeats one motion over frames 0..9" "$out/run.log" || { echo "no warning for 00's fill"; exit 1; }
test "$(grep -c "repeats one motion" "$out/run.log")" -eq 1 || { echo "fills flagged beyond 00"; exit 1; }
grep -q "Ground truth check: .* over 00: frames 0..9\. " "$out/report.md" || { echo "report.md lacks the check"; exit 1; }
/usr/bin/python3 - "$out/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["notes"].get("ground_truth_fills") == "00: frames 0..9", r["notes"]
# Against measured ground truth (01..05) the odometry is good to a few cm a frame (bench: 1.0-2.5 cm).
rpe = {s["name"]: s["odometry"]["rpe_t_cm"] for s in r["sequences"]}
bad = {n: v for n, v in rpe.items() if n != "00" and not v < 4.0}
assert not bad, f"one-frame RPE above 4 cm: {bad}"
print("RPE (cm):", {n: round(v, 2) for n, v in rpe.items()})
PY
for s in 00 01 02 03 04 05; do
  test "$(wc -l < "$out/poses/odometry/$s.txt")" -eq 10 || { echo "poses/odometry/$s.txt: not 10 poses"; exit 1; }
done
echo "kitti_snippets: ok"
