# Benchmark suite (scripts/suite.sh): seven 300-frame stretches in one shared world, calibration and range-walk biases 0.9 times the default, another sensor unit (seed).
# Added (session 18) as held out: first run after stages.calibrate.constant, constant_shrink and constant_domain_ratio were chosen on the other configurations.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-shared-seven
output: results/suite/shared-seven
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 1433
    sensor: {model: hdl64}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.135, range_sigma: 0.0135}
      range_walk: {walk_m: 0.036}
    deskew: true
    world: {seed: shared}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
