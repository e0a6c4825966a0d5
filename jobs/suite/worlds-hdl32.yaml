# Benchmark suite (scripts/suite.sh): an HDL-32E instead of the HDL-64E, five 300-frame stretches, a world per sequence, default bias sizes.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-hdl32
output: results/suite/worlds-hdl32
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 121
    sensor: {model: hdl32}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
