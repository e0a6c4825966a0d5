# Benchmark suite (scripts/suite.sh): five 300-frame stretches in one shared world, calibration and range-walk biases 1.5 times the default, another sensor unit (seed).
# Added (session 18) as held out, third round: first run after calibrate.constant_domain_ratio 4 was chosen on every other configuration.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-shared-large-b
output: results/suite/shared-large-b
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2221
    sensor: {model: hdl64}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.225, range_sigma: 0.0225}
      range_walk: {walk_m: 0.06}
    deskew: true
    world: {seed: shared}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
