# The paper's Table I on a real KITTI odometry download: leave-one-sequence-out cross-validation
# over the 11 training sequences. Give the root on the command line:
#   debias run jobs/kitti-train-cv.yaml --set dataset.root=/data/kitti/dataset
name: kitti-train-cv
output: results/kitti-train-cv
kappa: 10
dataset:
  kind: kitti
  root: /path/to/kitti/dataset
  sequences: ["00", "01", "02", "03", "04", "05", "06", "07", "08", "09", "10"]
  vertical_angle_correction_deg: 0.0   # 0.205 = KISS-ICP's fix; off is the paper's setting
stages:
  # Not yet measured on real ground truth (KITTI's GPS/INS poses carry centimetres of error, at
  # which the per-laser equations are learned), and n(n-1) extra full-length odometry runs.
  calibrate:
    enabled: false
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
  cv:
    dofs: [z, roll, pitch]
    features: {z: normals3, roll: azimuth16, pitch: normals3}
    gp:
      method: vfe
      inducing_points: 128
      restarts: 3
