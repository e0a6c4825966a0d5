# Odometry benchmark through stops (issue #22): the built-in stop_and_go path (cruise, brake to a
# stop, stand 3 s, pull away, creep at walking speed, a 2 m reverse, a turn on the spot, cruise),
# every bias of the sensor on, raw scans (each point at its own firing time, per-point times
# kept), so the continuous-time estimate must deskew through standing, creeping and reversing;
# and the first 800 frames of KITTI 07, with its stop.
#   debias run jobs/bench-odometry-stops.yaml --stages extract,odometry,errors,report
# and the same scans deskewed, for comparison:
#   debias run jobs/bench-odometry-stops.yaml --stages extract,odometry,errors,report \
#     --set output=results/odometry/bench-stops-deskewed --set dataset.sim.deskew=true
name: bench-odometry-stops
output: results/odometry/bench-stops
kappa: 10
dataset:
  kind: sim
  sim:
    seed: 2026
    sensor: {model: hdl64}
    biases: {preset: all, motion_distortion: {enabled: true}}
    deskew: false
    sequences:
      - {name: "s00", path: {kind: stop_and_go, length: 300, speed: 10}}
      # the same, turning on the spot with a step in yaw rate (a skid-steer robot)
      - {name: "s01", path: {kind: stop_and_go, length: 300, speed: 10, turn_ramp_seconds: 0}}
      # KITTI 07's first 800 frames: its stop at frames ~697-710 (issue #22's raw-scan failure).
      - {name: "07", poses: ../shared/data/kitti-gt/poses/07.txt, max_frames: 800}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
  odometry:
    continuous_time: true
