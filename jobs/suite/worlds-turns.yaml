# Benchmark suite (scripts/suite.sh): drives that turn: three loops of different sizes and speeds and two turning KITTI stretches, a world per sequence, default bias sizes.
# Added (session 13) as held out: first run after selection_min_step and selection_effect_limit were fixed on the other configurations.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-turns
output: results/suite/worlds-turns
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 611
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "loop-s", path: {kind: loop, length: 150, speed: 5}, max_frames: 300}
      - {name: "loop-m", path: {kind: loop, length: 300, speed: 9}, max_frames: 300}
      - {name: "loop-l", path: {kind: loop, length: 500, speed: 12}, max_frames: 300}
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
