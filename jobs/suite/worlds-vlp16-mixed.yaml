# Benchmark suite (scripts/suite.sh): a VLP-16 (another unit), two KITTI stretches and three built-in paths (hills, stop-and-go, a loop), 300 frames each, a world per sequence, default bias sizes.
# Added (session 20) as held out, fifth round: first run with the default of session 18, unchanged since.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-vlp16-mixed
output: results/suite/worlds-vlp16-mixed
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 4327
    sensor: {model: vlp16}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
      - {name: "hills", path: {kind: hills, length: 300, speed: 10, hill_amplitude: 3, hill_wavelength: 200}, max_frames: 300}
      - {name: "stopgo", path: {kind: stop_and_go, length: 200, speed: 9}, max_frames: 300}
      - {name: "loop", path: {kind: loop, length: 350, speed: 11}, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
