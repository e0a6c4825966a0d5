# Benchmark suite (scripts/suite.sh): five 400-frame stretches, a world per sequence, default bias sizes, another sensor unit (seed).
# Added (session 19) as held out, fourth round: first run with the default of session 18, unchanged this session (calibrate.plane_radius stays off).
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-default-e
output: results/suite/worlds-default-e
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 3203
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 400}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 400}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 400}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 400}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 400}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
