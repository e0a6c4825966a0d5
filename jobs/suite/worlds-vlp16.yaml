# Benchmark suite (scripts/suite.sh): a VLP-16 instead of the HDL-64E, five 300-frame stretches, a world per sequence, default bias sizes.
# Added (session 13) as held out: first run after selection_min_step and selection_effect_limit were fixed on the other configurations.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-vlp16
output: results/suite/worlds-vlp16
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 733
    sensor: {model: vlp16}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
