# Benchmark suite (scripts/suite.sh): five 300-frame stretches in one shared world, default bias sizes, another sensor unit (seed).
# Added (session 19) as held out, fourth round: first run with the default of session 18, unchanged this session (calibrate.plane_radius stays off).
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-shared-default-c
output: results/suite/shared-default-c
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 3307
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: shared}
    sequences:
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
