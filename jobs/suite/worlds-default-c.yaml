# Benchmark suite (scripts/suite.sh): a fourth sensor unit (seed), five 300-frame stretches, a world per sequence, calibration and range-walk biases 1.25 times the default.
# Added (session 10) after stages.cv.constant: per_metre was chosen on the other configurations: its first run is held out.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-default-c
output: results/suite/worlds-default-c
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 733
    sensor: {model: hdl64}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.1875, range_sigma: 0.01875}
      range_walk: {walk_m: 0.05}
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
