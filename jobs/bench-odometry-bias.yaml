# Odometry benchmark: which bias source of the simulated HDL-64E moves the odometry most (issue
# #22). The first 400 frames of the KITTI 07 and 05 paths, deskewed scans (like the KITTI
# release), every bias source on at its default size; scripts/bench_bias_sources.sh runs the same
# job with each source alone (--set dataset.sim.biases.preset=none plus that source) and with
# none, and writes results/odometry/bias-sources.md.
#   debias run jobs/bench-odometry-bias.yaml --stages extract,odometry,errors,report
name: bench-odometry-bias
output: results/odometry/bias-sources/all
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2026
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    sequences:
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 400}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 400}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
