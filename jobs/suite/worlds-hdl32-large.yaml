# Benchmark suite (scripts/suite.sh): an HDL-32E with calibration and range-walk biases 1.5 times the default, five 300-frame stretches, a world per sequence.
# Added (session 18) as held out: first run after stages.calibrate.constant, constant_shrink and constant_domain_ratio were chosen on the other configurations.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-hdl32-large
output: results/suite/worlds-hdl32-large
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 1567
    sensor: {model: hdl32}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.225, range_sigma: 0.0225}
      range_walk: {walk_m: 0.06}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
