# Benchmark suite (scripts/suite.sh): six 300-frame stretches, a world per sequence, calibration and range-walk biases 1.5 times the default, another sensor unit (seed).
# Added (session 18) as held out, second round: first run after calibrate.constant_domain_ratio became the climbing-alike rule (chosen on every other configuration, worlds-hills included).
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-large-b
output: results/suite/worlds-large-b
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2003
    sensor: {model: hdl64}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.225, range_sigma: 0.0225}
      range_walk: {walk_m: 0.06}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
