# The simulator along the 11 real KITTI trajectories (../shared/data/kitti-gt), full length and
# resolution, the default physical biases on, deskewed like the KITTI release. 23,201 frames.
#   debias run jobs/sim-kitti.yaml
name: sim-kitti
output: results/sim-kitti
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2026
    sensor: {model: hdl64}
    biases: {preset: all}
    deskew: true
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
  cv:
    dofs: [z, roll, pitch]
    # The paper's inputs, plus for z and pitch the odometry's own velocity (velocity6), chosen by
    # leave-one-sequence-out CV on these sequences as the paper chose its features on KITTI 00..10.
    # Each window error sees its inputs averaged over the window (inputs: window, the default).
    features: {z: normals3+velocity6, roll: azimuth16, pitch: normals3+velocity6}
    gp:
      method: vfe
      inducing_points: 128
      restarts: 3
