# Benchmark suite (scripts/suite.sh): five 300-frame stretches of KITTI paths, a world per sequence, default bias sizes.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-default
output: results/suite/worlds-default
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 101
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
