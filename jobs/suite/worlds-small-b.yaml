# Benchmark suite (scripts/suite.sh): five 300-frame stretches, a world per sequence, calibration and range-walk biases half the default (little to gain, so mostly a test of doing no harm), another sensor unit (seed).
# Added (session 20) as held out, fifth round: first run with the default of session 18, unchanged since.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-small-b
output: results/suite/worlds-small-b
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 4211
    sensor: {model: hdl64}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.075, range_sigma: 0.0075}
      range_walk: {walk_m: 0.02}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt, max_frames: 300}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
