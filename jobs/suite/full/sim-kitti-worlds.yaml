# Benchmark suite, full length (scripts/suite.sh --full): sim-kitti with a world per sequence: the 11 KITTI paths
# at full length (23,201 frames), default bias sizes, default correction settings (no stages.cv key).
name: suite-sim-kitti-worlds
output: results/suite/sim-kitti-worlds
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2026
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
    world: {seed: per_sequence}
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt}
      - {name: "01", poses: ../shared/data/kitti-gt/poses/01.txt}
      - {name: "02", poses: ../shared/data/kitti-gt/poses/02.txt}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt}
      - {name: "04", poses: ../shared/data/kitti-gt/poses/04.txt}
      - {name: "05", poses: ../shared/data/kitti-gt/poses/05.txt}
      - {name: "06", poses: ../shared/data/kitti-gt/poses/06.txt}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt}
      - {name: "08", poses: ../shared/data/kitti-gt/poses/08.txt}
      - {name: "09", poses: ../shared/data/kitti-gt/poses/09.txt}
      - {name: "10", poses: ../shared/data/kitti-gt/poses/10.txt}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
