# Benchmark suite (scripts/suite.sh): six 300-frame stretches in one shared world, calibration and range-walk biases 0.75 times the default, another sensor unit (seed).
# Added (session 13) as held out: first run after selection_min_step and selection_effect_limit were fixed on the other configurations.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-shared-six-small
output: results/suite/shared-six-small
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 857
    sensor: {model: hdl64}
    biases:
      preset: all
      calibration: {elevation_sigma_deg: 0.1125, range_sigma: 0.01125}
      range_walk: {walk_m: 0.03}
    deskew: true
    world: {seed: shared}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt, max_frames: 300}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt, max_frames: 300}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt, max_frames: 300}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt, max_frames: 300}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
