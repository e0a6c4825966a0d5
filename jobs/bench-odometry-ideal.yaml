# Odometry benchmark on an ideal simulated sensor (issue 6): every bias source off, only the
# HDL-64E's 2 cm range noise and random dropouts, scans deskewed (like the KITTI release), full
# resolution, the first 400 frames of four real KITTI trajectories (../shared/data/kitti-gt).
# Target: KITTI drift (devkit total) <= 0.3 %. Same seed and world as jobs/sim-kitti-short.yaml.
#   debias run jobs/bench-odometry-ideal.yaml --stages extract,odometry,errors,report
name: bench-odometry-ideal
output: results/odometry/bench-ideal
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2026
    sensor: {model: hdl64}
    biases: {preset: none}
    deskew: true
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 400}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 400}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 400}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 400}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
