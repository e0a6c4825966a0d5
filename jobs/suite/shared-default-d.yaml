# Benchmark suite (scripts/suite.sh): six 300-frame stretches in one shared world (every path starts in the same district), default bias sizes, another sensor unit (seed).
# Added (session 20) as held out, fifth round: first run with the default of session 18, unchanged since.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-shared-default-d
output: results/suite/shared-default-d
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 4409
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
