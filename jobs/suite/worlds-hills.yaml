# Benchmark suite (scripts/suite.sh): synthetic drives over hills of three sizes, a straight and a loop, a world per sequence, default bias sizes.
# Added (session 18) as held out: first run after stages.calibrate.constant, constant_shrink and constant_domain_ratio were chosen on the other configurations.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-hills
output: results/suite/worlds-hills
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 1201
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "hills-low", path: {kind: hills, length: 300, speed: 12, hill_amplitude: 1, hill_wavelength: 100}, max_frames: 300}
      - {name: "hills-mid", path: {kind: hills, length: 300, speed: 8, hill_amplitude: 2, hill_wavelength: 150}, max_frames: 300}
      - {name: "hills-high", path: {kind: hills, length: 300, speed: 10, hill_amplitude: 5, hill_wavelength: 200}, max_frames: 300}
      - {name: "straight", path: {kind: straight, length: 300, speed: 10}, max_frames: 300}
      - {name: "loop", path: {kind: loop, length: 250, speed: 8}, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
