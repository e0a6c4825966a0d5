#!/usr/bin/env bash
# The smoke job end to end: every stage, then the report is checked field by field and its
# metric recomputed from the written trajectories; a second run must skip every stage.
# Usage: smoke.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2
out=$(mktemp -d /tmp/debias-smoke.XXXXXX)
trap 'rm -rf "$out"' EXIT
start=$(date +%s)
"$debias" run "$src/jobs/smoke.yaml" --set output="$out" 2> "$out/run.log" || { tail -40 "$out/run.log"; exit 1; }
echo "smoke job: $(( $(date +%s) - start )) s"
/usr/bin/python3 "$src/tests/integration/check_report.py" "$debias" "$out"
# The sequence without ground truth is corrected by the trained model (train/apply).
applied="$out/poses/applied/t00.txt"
test -s "$applied" || { echo "no $applied"; exit 1; }
test "$(wc -l < "$applied")" -eq "$(wc -l < "$out/poses/odometry/t00.txt")" || { echo "$applied: wrong length"; exit 1; }
if grep -qiE "nan|inf" "$applied"; then echo "$applied: non-finite pose"; exit 1; fi
# A rerun finds every stage complete for the same job hash.
"$debias" run "$src/jobs/smoke.yaml" --set output="$out" 2> "$out/rerun.log"
for stage in extract odometry; do
  grep -q "$stage s00: complete for this job, skipped" "$out/rerun.log" || { echo "rerun recomputed $stage"; cat "$out/rerun.log"; exit 1; }
done
grep -q "cv: complete for this job, skipped" "$out/rerun.log" || { echo "rerun recomputed cv"; exit 1; }
# schemas/store.md promises software_version on every file's root, model.h5 included.
/usr/bin/python3 -c "import h5py, sys; sys.exit('software_version' not in h5py.File(sys.argv[1], 'r').attrs)" \
  "$out/model.h5" || { echo "model.h5 has no software_version"; exit 1; }
# calibrate (on by default, so the first run computed it): each training drive's per-laser
# equations at its truth, and per held-out drive the calibration of the others, its odometry and
# the nested runs' drift; correct states its decision. With the correct stage's settings changed
# (compare_with_gp off, so that the calibrated path, blended at calibrate.scale, is taken where
# accepted) the calibrate stage is still current and skipped.
grep -q "stage calibrate" "$out/run.log" && ! grep -q "calibrate: off" "$out/run.log" ||
  { echo "the default run did not run the calibrate stage"; exit 1; }
cal=(--set output="$out" --set stages.calibrate.enabled=true --set stages.calibrate.compare_with_gp=false
     --set stages.calibrate.constant=false --set stages.calibrate.scale=0.5 --stages calibrate,correct,apply,report)
"$debias" run "$src/jobs/smoke.yaml" "${cal[@]}" 2> "$out/calibrate.log" || { tail -20 "$out/calibrate.log"; exit 1; }
"$debias" run "$src/jobs/smoke.yaml" "${cal[@]}" 2> "$out/calibrate-rerun.log"
grep -q "calibrate: every fold complete for this job, skipped" "$out/calibrate-rerun.log" ||
  { echo "rerun recomputed calibrate"; cat "$out/calibrate-rerun.log"; exit 1; }
"$debias" status "$src/jobs/smoke.yaml" --set output="$out" --set stages.calibrate.enabled=true | grep -q "calibrate complete" ||
  { echo "status does not show the calibrate stage complete"; exit 1; }
"$debias" status "$src/jobs/smoke.yaml" --set output="$out" --set stages.calibrate.enabled=false | grep -q "calibrate off" ||
  { echo "status does not show the calibrate stage off"; exit 1; }
/usr/bin/python3 - "$out/store" s00 s01 s02 s03 <<'PY'
import sys, h5py, numpy as np
store, seqs = sys.argv[1], sys.argv[2:]
applied_any = False
for s in seqs:
    eq = h5py.File(f"{store}/{s}/lasers.h5", "r")["lasers/equations"][:]
    assert eq.shape[1] == 5 and np.isfinite(eq).all() and (eq[:, 0] > 0).sum() >= 32, f"{s}: equations {eq.shape}"
    g = h5py.File(f"{store}/{s}/calibrated.h5", "r")["calibrated"]
    assert g["poses"].shape[0] == h5py.File(f"{store}/{s}/odometry.h5", "r")["odometry/poses"].shape[0], s
    inner = g["inner_drift"][:]
    assert inner.shape == (len(seqs) - 1, 2) and np.isfinite(inner).all(), f"{s}: inner drift {inner}"
    names = g.attrs["inner_sequences"]
    names = names.decode() if isinstance(names, bytes) else names
    assert sorted(names.split() + [s]) == sorted(seqs), f"{s}: inner sequences {names}"
    for t in names.split():  # the nested runs' trajectories, which the per-metre constant learns from
        assert g[f"inner/{t}/poses"].shape == h5py.File(f"{store}/{t}/odometry.h5", "r")["odometry/poses"].shape, t
    c = h5py.File(f"{store}/{s}/corrected.h5", "r")["corrected"]
    source, why = (v.decode() if isinstance(v, bytes) else v for v in (c.attrs["source"], c.attrs["calibration"]))
    assert source in ("gp", "calibration") and len(why) > 10, f"{s}: decision {source} {why}"
    assert (source == "calibration") == why.startswith("calibration applied at scale"), f"{s}: {source} but {why}"
    assert "per metre" not in why, f"{s}: stages.calibrate.constant=false, yet the constant was weighed: {why}"
    print(f"correct {s}: {source}: {why}")
    if source == "calibration":  # applied at scale 0.5: its end point halfway between the two runs
        end = lambda path, group: h5py.File(f"{store}/{s}/{path}.h5", "r")[f"{group}/poses"][-1][:3, 3]
        plain, full, applied = end("odometry", "odometry"), end("calibrated", "calibrated"), end("corrected", "corrected")
        half = np.linalg.norm(full - plain) / 2
        assert half > 1e-3 and abs(np.linalg.norm(applied - plain) - half) < 0.3 * half, f"{s}: not halfway"
        applied_any = True
assert applied_any, "no held-out drive took the calibration"
# The drive without ground truth: its odometry with every training drive's calibration, and
# apply's decision from the folds' outer runs, stated, and as applied (halfway at scale 0.5).
g = h5py.File(f"{store}/t00/calibrated.h5", "r")["calibrated"]
odo = h5py.File(f"{store}/t00/odometry.h5", "r")["odometry/poses"]
assert g["poses"].shape == odo.shape, f"t00: calibrated poses {g['poses'].shape}"
names = g.attrs["training_sequences"]
assert sorted((names.decode() if isinstance(names, bytes) else names).split()) == sorted(seqs), names
a = h5py.File(f"{store}/t00/applied.h5", "r")["applied"]
source, why = (v.decode() if isinstance(v, bytes) else v for v in (a.attrs["source"], a.attrs["calibration"]))
assert (source == "calibration") == why.startswith("calibration applied at scale"), f"t00: {source} but {why}"
print(f"apply t00: {source}: {why}")
import json
notes = json.load(open(f"{store}/../report.json"))["notes"]
expected = "t00: the calibration of every training drive" if source == "calibration" else "t00: the trained model"
assert notes.get("applied") == expected, f"report.json notes {notes.get('applied')!r}, applied.h5 says {source}"
if source == "calibration":
    plain, full, applied = odo[-1][:3, 3], g["poses"][-1][:3, 3], a["poses"][-1][:3, 3]
    half = np.linalg.norm(full - plain) / 2
    assert half > 1e-3 and abs(np.linalg.norm(applied - plain) - half) < 0.3 * half, "t00: not halfway"
PY
# With the per-metre constant as a second candidate (stages.calibrate.constant, opt-in) the
# correct stage alone reruns; whichever it applies, it says which and why.
"$debias" run "$src/jobs/smoke.yaml" --set output="$out" --set stages.calibrate.enabled=true \
  --set stages.calibrate.compare_with_gp=false --set stages.calibrate.scale=0.5 --set stages.calibrate.constant=true \
  --stages correct \
  2> "$out/calibrate-constant.log" ||
  { tail -20 "$out/calibrate-constant.log"; exit 1; }
/usr/bin/python3 - "$out/store" s00 s01 s02 s03 <<'PY'
import sys, h5py
store, seqs = sys.argv[1], sys.argv[2:]
for s in seqs:
    c = h5py.File(f"{store}/{s}/corrected.h5", "r")["corrected"]
    source, why = (v.decode() if isinstance(v, bytes) else v for v in (c.attrs["source"], c.attrs["calibration"]))
    assert (source == "calibration") == (" applied at scale " in why), f"{s}: {source} but {why}"
    assert "per metre" in why, f"{s}: the constant candidate is not weighed: {why}"
    print(f"correct {s} (with the constant): {source}: {why}")
PY
# The report's Time section does not wait for a cv: without store/cv.h5 it still shows extract and
# odometry, only the cv row is left out.
rm "$out/store/cv.h5"
"$debias" report "$src/jobs/smoke.yaml" --set output="$out" --force 2> "$out/report.log" || { cat "$out/report.log"; exit 1; }
grep -q "^## Time" "$out/report.md" || { echo "report without a cv has no Time section"; exit 1; }
if grep -q "cv (wall)" "$out/report.md"; then echo "report without a cv shows a cv time"; exit 1; fi
echo "smoke: ok"
