# Benchmark suite (scripts/suite.sh): five 300-frame stretches, a world per sequence, calibration and range-walk biases 1.5 times the default, another sensor unit (seed).
# Added (session 19) as held out, fourth round: first run with the default of session 18, unchanged this session (calibrate.plane_radius stays off).
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-large-c
output: results/suite/worlds-large-c
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 3401
    sensor: {model: hdl64}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.225, range_sigma: 0.0225}
      range_walk: {walk_m: 0.06}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt, max_frames: 300}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
