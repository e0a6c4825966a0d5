# Benchmark suite (scripts/suite.sh): five synthetic drives at different speeds (6 and 15 m/s straight, hills at 10, a loop at 8, stop-and-go), a world per sequence, default bias sizes.
# Added (session 10) after stages.cv.constant: per_metre was chosen on the other configurations: its first run is held out.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-mixed-speed
output: results/suite/worlds-mixed-speed
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 523
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "slow", path: {kind: straight, length: 180, speed: 6}, max_frames: 300}
      - {name: "fast", path: {kind: straight, length: 450, speed: 15}, max_frames: 300}
      - {name: "hills", path: {kind: hills, length: 300, speed: 10}, max_frames: 300}
      - {name: "loop", path: {kind: loop, length: 240, speed: 8}, max_frames: 300}
      - {name: "stopgo", path: {kind: stop_and_go, length: 200, speed: 8}, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
