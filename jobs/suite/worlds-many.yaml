# Benchmark suite (scripts/suite.sh): all eleven KITTI paths, 300 frames each, a world per sequence, default bias sizes: many sequences.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-many
output: results/suite/worlds-many
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 106
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt, max_frames: 300}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
