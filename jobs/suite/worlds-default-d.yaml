# Benchmark suite (scripts/suite.sh): a fifth sensor unit (seed), five 300-frame stretches, a world per sequence, default bias sizes.
# Added (session 18) as held out: first run after stages.calibrate.constant, constant_shrink and constant_domain_ratio were chosen on the other configurations.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-default-d
output: results/suite/worlds-default-d
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 947
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt, max_frames: 300}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
