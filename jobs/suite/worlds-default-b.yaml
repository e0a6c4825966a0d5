# Benchmark suite (scripts/suite.sh): another sensor unit (seed), five other 300-frame stretches, a world per sequence, default bias sizes.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-default-b
output: results/suite/worlds-default-b
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 105
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
