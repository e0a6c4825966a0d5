# The paper's KITTI test flow: train on 00..10, correct 11..21 (no ground truth), write the
# corrected trajectories for the leaderboard:
#   debias run jobs/kitti-test.yaml --set dataset.root=/data/kitti/dataset
name: kitti-test
output: results/kitti-test
kappa: 10
dataset:
  kind: kitti
  root: /path/to/kitti/dataset
  sequences: ["00", "01", "02", "03", "04", "05", "06", "07", "08", "09", "10"]
  test_sequences: ["11", "12", "13", "14", "15", "16", "17", "18", "19", "20", "21"]
stages:
  # Not yet measured on real ground truth (KITTI's GPS/INS poses carry centimetres of error, at
  # which the per-laser equations are learned), and n(n-1) extra full-length odometry runs.
  calibrate:
    enabled: false
  extract:
    eps_intensity: auto
    eps_planarity: auto
  cv:
    dofs: [z, roll, pitch]
    gp:
      method: vfe
      inducing_points: 128
      restarts: 3
