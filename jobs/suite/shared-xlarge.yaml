# Benchmark suite (scripts/suite.sh): five 300-frame stretches in one shared world, calibration and range-walk biases twice the default (a stress case: the odometry itself fails on some sequences).
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-shared-xlarge
output: results/suite/shared-xlarge
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 102
    sensor: {model: hdl64}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.3, range_sigma: 0.03}
      range_walk: {walk_m: 0.08}
    deskew: true
    world: {seed: shared}
    sequences:
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt, max_frames: 300}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
