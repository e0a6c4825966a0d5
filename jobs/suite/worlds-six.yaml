# Benchmark suite (scripts/suite.sh): six 400-frame stretches, a world per sequence, calibration and range-walk biases 1.25 times the default.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-six
output: results/suite/worlds-six
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 141
    sensor: {model: hdl64}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.1875, range_sigma: 0.01875}
      range_walk: {walk_m: 0.05}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt, max_frames: 400}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 400}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 400}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 400}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 400}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 400}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
