# Benchmark suite (scripts/suite.sh): five 300-frame stretches with an almost ideal sensor (calibration errors a tenth of the default, nothing else): the right correction is none.
# Default correction settings: the suite judges the defaults, so no stages.cv key is set here.
name: suite-worlds-ideal
output: results/suite/worlds-ideal
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 104
    sensor: {model: hdl64}
    biases:
      preset: none
      calibration: {enabled: true, elevation_sigma_deg: 0.02, range_sigma: 0.002}
    deskew: true
    world: {seed: per_sequence}
    sequences:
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
