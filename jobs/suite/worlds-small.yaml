# Benchmark suite (scripts/suite.sh): five 300-frame stretches, a world per sequence, calibration and range-walk biases half the default.
# Added (session 18) as held out, third round: first run after calibrate.constant_domain_ratio 4 was chosen on every other configuration.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-small
output: results/suite/worlds-small
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2447
    sensor: {model: hdl64}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.075, range_sigma: 0.0075}
      range_walk: {walk_m: 0.02}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
