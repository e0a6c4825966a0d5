# The issue #22 comparison beside KISS-ICP with what debias adds on top of its odometry: the same
# sensor unit (seed 2026, HDL-64E, every bias on, deskewed) and the same first 800 frames of the
# KITTI 07 and 05 paths as jobs/bench-odometry-kiss.yaml (the same scans: the world is a function
# of the seed and each path), plus four more drives of that unit with ground truth (00, 02, 08,
# 09). Leave-one-sequence-out over all six: the calibrate stage learns the unit's per-laser errors
# at the training drives' true poses and reruns each held-out drive's odometry with them; the
# correct stage picks per held-out drive what the training folds support. What 07 and 05 get is
# learned without them. scripts/bench_odometry_kiss.sh runs it (its `*-pipeline` rows).
#   debias run jobs/bench-odometry-kiss-calibrated.yaml
name: bench-odometry-kiss-calibrated
output: results/odometry/kiss-comparison/all-pipeline
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2026
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    sequences:
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 800}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 800}
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 800}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 800}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 800}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 800}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
