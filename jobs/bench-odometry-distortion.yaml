# Odometry benchmark on motion-distorted scans (issue 6): an ideal simulated sensor (biases off,
# 2 cm range noise) with motion distortion on and the raw output (each point in the sensor frame
# at its own firing time, per-point times kept), the first 300 frames of three KITTI trajectories.
# Target: the continuous-time odometry (this job) at most half the error of the discrete one,
# which is the same store with `continuous_time: false`:
#   debias run jobs/bench-odometry-distortion.yaml --stages extract,odometry,errors,report
#   (copy results/odometry/bench-distortion/store to results/odometry/bench-distortion-discrete/store)
#   debias run jobs/bench-odometry-distortion.yaml --stages odometry,errors,report \
#     --set output=results/odometry/bench-distortion-discrete --set stages.odometry.continuous_time=false
name: bench-odometry-distortion
output: results/odometry/bench-distortion
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2026
    sensor: {model: hdl64}
    biases: {preset: none, motion_distortion: {enabled: true}}
    deskew: false
    sequences:
      - {name: "00", poses: ../shared/data/kitti-gt/poses/00.txt, max_frames: 300}
      - {name: "03", poses: ../shared/data/kitti-gt/poses/03.txt, max_frames: 300}
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 300}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
  odometry:
    continuous_time: true
