# Benchmark suite (scripts/suite.sh): an HDL-32E of another seed, five other 300-frame stretches, a world per sequence, default bias sizes.
# Added (session 18) as held out, third round: first run after calibrate.constant_domain_ratio 4 was chosen on every other configuration.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-hdl32-b
output: results/suite/worlds-hdl32-b
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2333
    sensor: {model: hdl32}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt, max_frames: 300}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
