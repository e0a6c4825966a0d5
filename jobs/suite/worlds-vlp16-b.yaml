# Benchmark suite (scripts/suite.sh): a VLP-16 (another unit), five 300-frame stretches, a world per sequence, default bias sizes.
# Added (session 19) as held out, fourth round: first run with the default of session 18, unchanged this session (calibrate.plane_radius stays off).
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-vlp16-b
output: results/suite/worlds-vlp16-b
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 3111
    sensor: {model: vlp16}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt, max_frames: 300}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
