# Benchmark suite (scripts/suite.sh): five other 300-frame stretches in one shared world, default bias sizes, another sensor unit (seed).
# Added (session 18) as held out, second round: first run after calibrate.constant_domain_ratio became the climbing-alike rule (chosen on every other configuration, worlds-hills included).
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-shared-default-b
output: results/suite/shared-default-b
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 1907
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: shared}
    sequences:
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt, max_frames: 300}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
