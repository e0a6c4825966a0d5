# Benchmark suite (scripts/suite.sh): an HDL-32E (another unit), five 300-frame stretches, a world per sequence, calibration bias 1.25 times the default.
# Added (session 20) as held out, fifth round: first run with the default of session 18, unchanged since.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-hdl32-c
output: results/suite/worlds-hdl32-c
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 4103
    sensor: {model: hdl32}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.1875, range_sigma: 0.01875}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
