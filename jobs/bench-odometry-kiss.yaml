# Odometry benchmark beside KISS-ICP (issue #22): the first 800 frames of the KITTI 07 and 05
# paths, `debias simulate --seed 2026`'s sensor with every bias on, deskewed scans (like the KITTI
# release). KISS-ICP v1.2.3 (its default config, the 0.205 degree fix off) measured 0.162 % / 0.171 %
# on these scans; scripts/bench_odometry_kiss.sh runs this job with and without the per-laser
# self-calibration and with the ideal sensor, and writes results/odometry/kiss-comparison.md.
#   debias run jobs/bench-odometry-kiss.yaml --stages extract,odometry,errors,report
name: bench-odometry-kiss
output: results/odometry/kiss-comparison/all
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
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
