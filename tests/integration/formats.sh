#!/usr/bin/env bash
# Every input format on the same frames: KITTI snippet 01 converted (convert_scans.py) into a
# folder of .bin, binary and ASCII PCD, binary and ASCII PLY (other field orders, extra fields)
# and a ROS bag must give the KITTI layout's odometry bit for bit (the same float32 points, the
# same times); the ground truth as a TUM file and as a bag's PoseStamped topic gives the KITTI
# file's to 1e-5 (the quaternions' rotations are orthonormal, KITTI's 7-digit ones are not). Every trajectory comes as KITTI and TUM, and `debias evaluate` on the TUM pair
# of a published result reproduces its KITTI-format figures.
# Usage: formats.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2 data=$3
out=$(mktemp -d /tmp/debias-formats.XXXXXX)
trap '[ -n "${DEBIAS_KEEP:-}" ] || rm -rf "$out"' EXIT  # DEBIAS_KEEP=1 keeps it for a look
py=/usr/bin/python3
frames=10
"$py" "$src/tests/integration/convert_scans.py" "$data/kitti-snippets" 01 "$frames" "$out/in" > /dev/null
test -f "$out/in/scans.bag" || { echo "no bag written (python3-rosbag missing?)"; exit 1; }
stages=extract,odometry,errors,report
run() {  # run NAME JOB [--set ...]
  local name=$1 job=$2
  shift 2
  "$debias" run "$job" --set output="$out/$name" --set threads=2 --stages "$stages" "$@" 2> "$out/$name.log" ||
    { tail -30 "$out/$name.log"; exit 1; }
}
run kitti "$src/jobs/kitti-snippets.yaml" --set dataset.root="$data/kitti-snippets" --set 'dataset.sequences=["01"]' \
  --set dataset.max_frames=$frames
tr=$(cat "$out/in/Tr.yaml")
cat > "$out/folder.yaml" <<YAML
name: formats-folder
kappa: 2
dataset:
  kind: folder
  root: $out/in
  Tr: $tr
  folder:
    sequences:
      - {name: bin, scans: bin, times: times.txt, poses: poses.txt}
      - {name: pcd_binary, scans: pcd_binary, times: times.txt, poses: poses.txt}
      - {name: pcd_ascii, scans: pcd_ascii, times: times.txt, poses: poses.tum}
      - {name: ply_binary, scans: ply_binary, times: times.txt, poses: poses.txt}
      - {name: ply_ascii, scans: ply_ascii, times: times.txt, poses: poses.txt}
stages:
  extract: {eps_intensity: auto, eps_planarity: auto, target_fraction: 0.05}
YAML
run folder "$out/folder.yaml"
cat > "$out/bag.yaml" <<YAML
name: formats-rosbag
kappa: 2
dataset:
  kind: rosbag
  root: $out/in
  Tr: $tr
  rosbag:
    sequences:
      - {name: bag, bag: scans.bag, topic: /velodyne_points, pose_topic: /ground_truth}
      - {name: bag_posefile, bag: scans.bag, topic: /velodyne_points, poses: poses.txt}
stages:
  extract: {eps_intensity: auto, eps_planarity: auto, target_fraction: 0.05}
YAML
run rosbag "$out/bag.yaml"

"$py" - "$out" <<'PY'
import sys, h5py, numpy as np
out = sys.argv[1]
def poses(run, seq, stage="odometry"):
    with h5py.File(f"{out}/{run}/store/{seq}/{stage}.h5", "r") as f:
        return f[f"{stage}/poses"][()]
def text(path):
    return open(path).read()
ref = poses("kitti", "01")
ref_txt = text(f"{out}/kitti/poses/odometry/01.txt")
gt_txt = text(f"{out}/kitti/poses/ground_truth/01.txt")
runs = [("folder", s) for s in ("bin", "pcd_binary", "pcd_ascii", "ply_binary", "ply_ascii")] + \
       [("rosbag", "bag"), ("rosbag", "bag_posefile")]
for run, seq in runs:
    p = poses(run, seq)
    assert p.shape == ref.shape, (seq, p.shape, ref.shape)
    assert np.array_equal(p, ref), f"{seq}: odometry differs from the KITTI layout's by {np.abs(p - ref).max():.3g}"
    assert text(f"{out}/{run}/poses/odometry/{seq}.txt") == ref_txt, f"{seq}: poses/odometry/{seq}.txt differs"
    gt = np.loadtxt(f"{out}/{run}/poses/ground_truth/{seq}.txt")
    ref_gt = np.loadtxt(f"{out}/kitti/poses/ground_truth/01.txt")
    if seq in ("pcd_ascii", "bag"):
        # TUM file, PoseStamped topic: frame 0 moved to the identity, and a quaternion is a true
        # rotation where KITTI's 7-digit matrices are orthonormal only to ~1e-7.
        ref_gt = np.array([np.linalg.solve(np.vstack([ref_gt[0].reshape(3, 4), [0, 0, 0, 1]]),
                                           np.vstack([r.reshape(3, 4), [0, 0, 0, 1]]))[:3].ravel() for r in ref_gt])
        assert np.abs(gt - ref_gt).max() < 1e-5, f"{seq}: ground truth differs by {np.abs(gt - ref_gt).max():.3g}"
    else:
        assert text(f"{out}/{run}/poses/ground_truth/{seq}.txt") == gt_txt, f"{seq}: ground truth differs"
    # The TUM twin: the same poses, stamped with the frame times.
    tum = np.loadtxt(f"{out}/{run}/poses/odometry/{seq}.tum")
    kitti_tum = np.loadtxt(f"{out}/kitti/poses/odometry/01.tum")
    assert tum.shape == (len(ref), 8) and np.abs(tum - kitti_tum).max() < 1e-12, f"{seq}: .tum differs"
print(f"formats: {len(runs)} inputs give the KITTI layout's odometry bit for bit over {len(ref)} frames")
PY

# Raw frames with per-point times (the simulator's, motion distortion on): the sidecar of the KITTI
# layout, a PCD `time` field and a bag's `t` field (unit and reference inferred) give the same
# deskewed odometry, which differs from the same scans taken as deskewed.
"$debias" simulate --trajectory "$data/kitti-gt/poses/00.txt" --out "$out/raw" --sequence 00 --frames $frames \
  --biases motion --azimuth-steps 1000 --threads 2 > "$out/raw.log" 2>&1 || { tail "$out/raw.log"; exit 1; }
"$py" "$src/tests/integration/convert_scans.py" "$out/raw" 00 "$frames" "$out/rawin" > /dev/null
run raw-kitti "$src/jobs/kitti-snippets.yaml" --set dataset.root="$out/raw" --set 'dataset.sequences=["00"]'
sed -e "s|root: $out/in|root: $out/rawin|" -e "s|Tr: .*|Tr: $(cat "$out/rawin/Tr.yaml")|" "$out/folder.yaml" > "$out/rawfolder.yaml"
run raw-folder "$out/rawfolder.yaml" --set 'dataset.folder.sequences=[{name: pcd, scans: pcd_binary, times: times.txt, poses: poses.txt}]'
run raw-flat "$out/rawfolder.yaml" --set 'dataset.folder.sequences=[{name: pcd, scans: pcd_binary, times: times.txt, poses: poses.txt}]' \
  --set dataset.point_time.enabled=false
sed -e "s|root: $out/in|root: $out/rawin|" -e "s|Tr: .*|Tr: $(cat "$out/rawin/Tr.yaml")|" "$out/bag.yaml" > "$out/rawbag.yaml"
run raw-bag "$out/rawbag.yaml"
grep -q "per-point times from field 't' in s, from the stamp" "$out/raw-bag.log" || { echo "bag: times not read"; exit 1; }
"$py" - "$out" <<'PY'
import sys, h5py, numpy as np
out = sys.argv[1]
def poses(run, seq):
    with h5py.File(f"{out}/{run}/store/{seq}/odometry.h5", "r") as f:
        return f["odometry/poses"][()]
ref = poses("raw-kitti", "00")
for run, seq in (("raw-folder", "pcd"), ("raw-bag", "bag"), ("raw-bag", "bag_posefile")):
    p = poses(run, seq)
    assert np.array_equal(p, ref), f"{run} {seq}: deskewed odometry differs by {np.abs(p - ref).max():.3g}"
flat = poses("raw-flat", "pcd")
assert np.abs(flat - ref).max() > 1e-6, "the per-point times changed nothing"
print(f"raw frames: PCD time field and bag t field give the sidecar's deskewed odometry bit for bit "
      f"(without the times it moves by {np.abs(flat - ref).max():.2g})")
PY

# The real HDL-32E pair (gicp-pair) as PCD (intensity) and as PLY (scalar_intensity), ordered by
# a "name time" times file: the same odometry from both files, near the pair's reference pose.
mkdir -p "$out/gicp/pcd" "$out/gicp/ply"
ln -s "$data"/gicp-pair/fast_gicp_*.pcd "$out/gicp/pcd/"
ln -s "$data"/gicp-pair/small_gicp_*.ply "$out/gicp/ply/"
printf 'fast_gicp_251370668.pcd 0.0\nfast_gicp_251371071.pcd 0.1\n' > "$out/gicp/pcd_times.txt"
printf 'small_gicp_target.ply 0.0\nsmall_gicp_source.ply 0.1\n' > "$out/gicp/ply_times.txt"
cat > "$out/gicp.yaml" <<YAML
name: formats-gicp
dataset:
  kind: folder
  root: $out/gicp
  folder:
    sequences:
      - {name: pcd, scans: pcd, times: pcd_times.txt}
      - {name: ply, scans: ply, times: ply_times.txt}
stages:
  extract: {eps_intensity: auto, eps_planarity: auto, target_fraction: 0.05}
YAML
stages=extract,odometry run gicp "$out/gicp.yaml"
"$py" - "$out" "$data/gicp-pair/small_gicp_T_target_source.txt" <<'PY'
import sys, numpy as np
out = sys.argv[1]
pcd = np.loadtxt(f"{out}/gicp/poses/odometry/pcd.txt")
ply = np.loadtxt(f"{out}/gicp/poses/odometry/ply.txt")
assert np.array_equal(pcd, ply), "the PCD and PLY of the gicp pair give different odometry"
T = np.vstack([pcd[1].reshape(3, 4), [0, 0, 0, 1]])
ref = np.loadtxt(sys.argv[2])
E = np.linalg.solve(ref, T)
dt, dr = np.linalg.norm(E[:3, 3]), np.degrees(np.arccos(min(1.0, (np.trace(E[:3, :3]) - 1) / 2)))
# Measured with the KITTI-tuned defaults on this HDL-32E pair: 7.9 cm, 0.17 deg from the reference
# (itself a GICP estimate).
assert dt < 0.1 and dr < 0.5, f"gicp pair: {dt:.3f} m, {dr:.3f} deg from the reference pose"
print(f"gicp pair: PCD = PLY, {dt * 100:.1f} cm and {dr:.2f} deg from the reference")
PY

# Bad input: one error naming the file and what is wrong, exit 2, before any stage runs.
expect_error() {  # expect_error JOB TEXT [--set ...]
  local job=$1 text=$2
  shift 2
  set +e
  "$debias" run "$job" --set output="$out/bad" --stages extract "$@" > "$out/bad.log" 2>&1
  local rc=$?
  set -e
  test $rc -eq 2 || { echo "expected exit 2, got $rc: $*"; cat "$out/bad.log"; exit 1; }
  grep -qF -- "$text" "$out/bad.log" || { echo "expected '$text': $*"; cat "$out/bad.log"; exit 1; }
}
expect_error "$out/bag.yaml" "has no topic '/nope' (topics: " --set 'dataset.rosbag.sequences[0].topic=/nope'
expect_error "$out/bag.yaml" "topic '/velodyne_points' is of type sensor_msgs/PointCloud2, not geometry_msgs/PoseStamped" \
  --set 'dataset.rosbag.sequences[0].pose_topic=/velodyne_points'
expect_error "$out/bag.yaml" "times.txt': cannot open it as a ROS 1 bag" --set 'dataset.rosbag.sequences[0].bag=times.txt' \
  --set 'dataset.rosbag.sequences[1].bag=times.txt'
"$py" -c 'import sys
for l in open(sys.argv[1]):
    if not l.startswith("#"):
        t, rest = l.split(" ", 1)
        print("%.9f %s" % (float(t) + 5, rest), end="")' "$out/in/poses.tum" > "$out/in/late.tum"
expect_error "$out/folder.yaml" "frame 0: time 0 s is outside the ground truth's 5 .. " \
  --set 'dataset.folder.sequences[2].poses=late.tum'
cp "$out/in/pcd_binary/000000.pcd" "$out/in/ply_binary/"
expect_error "$out/folder.yaml" "mixes scan formats (1 .pcd, 10 .ply)"
rm "$out/in/ply_binary/000000.pcd"
expect_error "$out/folder.yaml" "a folder dataset lists its sequences under folder.sequences" --set 'dataset.sequences=["01"]'

# evaluate: a published result and its ground truth, as KITTI and as TUM files.
ref="$data/reference-trajectories"
"$py" - "$ref/ground_truth_pose_06.txt" "$ref/data_06_pred.txt" "$out" <<'PY'
import sys, numpy as np
sys.path.insert(0, sys.argv[0])
def quaternion(R):
    t = np.trace(R)
    if t > 0:
        s = 2.0 * np.sqrt(1.0 + t)
        return ((R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s)
    i = int(np.argmax(np.diag(R))); j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
    q = [0.0] * 4
    q[i] = 0.25 * s; q[j] = (R[j, i] + R[i, j]) / s; q[k] = (R[k, i] + R[i, k]) / s; q[3] = (R[k, j] - R[j, k]) / s
    return q
for src, name in ((sys.argv[1], "gt"), (sys.argv[2], "result")):
    with open(f"{sys.argv[3]}/{name}.tum", "w") as f:
        for k, row in enumerate(np.loadtxt(src)):
            P = row.reshape(3, 4)
            f.write("%.9f %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n" % ((0.1 * k,) + tuple(P[:, 3]) + tuple(quaternion(P[:, :3]))))
PY
"$debias" evaluate --gt "$ref/ground_truth_pose_06.txt" --result "$ref/data_06_pred.txt" --name 06 \
  --out "$out/eval-kitti" --no-plots > "$out/eval-kitti.txt"
"$debias" evaluate --gt "$out/gt.tum" --result "$out/result.tum" --name 06 --out "$out/eval-tum" --no-plots \
  > "$out/eval-tum.txt"
diff "$out/eval-kitti.txt" "$out/eval-tum.txt" || { echo "evaluate: the TUM pair's table differs"; exit 1; }
grep -q "0.3373" "$out/eval-tum.txt" || { echo "evaluate: TUM pair does not give the published 0.3373 %"; cat "$out/eval-tum.txt"; exit 1; }
# The folder mode reads NN.tum with --format tum; a debias run's own outputs pair by time.
"$debias" evaluate --gt-dir "$out/folder/poses/ground_truth" --result-dir "$out/folder/poses/odometry" --format tum \
  --no-plots > "$out/eval-folder.txt" || { echo "evaluate --format tum on a run's outputs failed"; exit 1; }
grep -q "pcd_binary" "$out/eval-folder.txt" || { echo "evaluate --format tum: no pcd_binary row"; cat "$out/eval-folder.txt"; exit 1; }
echo "formats: ok"
