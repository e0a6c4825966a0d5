# Benchmark suite (scripts/suite.sh): two KITTI stretches, a long hills drive, a stop-and-go and a large loop, a world per sequence, default bias sizes, another sensor unit (seed).
# Added (session 18) as held out, third round: first run after calibrate.constant_domain_ratio 4 was chosen on every other configuration.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-mixed-b
output: results/suite/worlds-mixed-b
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2111
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
      - {name: "hills", path: {kind: hills, length: 330, speed: 11, hill_amplitude: 4, hill_wavelength: 250}, max_frames: 300}
      - {name: "stopgo", path: {kind: stop_and_go, length: 200, speed: 8}, max_frames: 300}
      - {name: "loop", path: {kind: loop, length: 400, speed: 12}, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
