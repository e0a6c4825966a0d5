# Benchmark suite (scripts/suite.sh): two KITTI stretches, one hills drive, a straight and a loop, a fifth world seed per sequence, default bias sizes.
# Added (session 18) as held out, second round: first run after calibrate.constant_domain_ratio became the climbing-alike rule (chosen on every other configuration, worlds-hills included).
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-hills-b
output: results/suite/worlds-hills-b
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 1811
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "hills", path: {kind: hills, length: 300, speed: 9, hill_amplitude: 3, hill_wavelength: 120}, max_frames: 300}
      - {name: "straight", path: {kind: straight, length: 360, speed: 12}, max_frames: 300}
      - {name: "loop", path: {kind: loop, length: 300, speed: 10}, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
