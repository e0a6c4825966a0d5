# Raw scans through stops (tests/integration/stops.sh, issue #22): the built-in stop_and_go path
# at 5 m/s (brake to a stop, stand 1 s, pull away, creep, reverse 2 m, turn 90 degrees on the
# spot, its yaw rate a step as a skid-steer robot turns), every bias on, motion distortion on and the
# raw scans kept, at full resolution (at 900
# firings a revolution the motion prior outweighs the fewer keypoints and the turn is missed, flagged suspect).
name: stops
threads: 2
kappa: 5
dataset:
  kind: sim
  sim:
    seed: 7
    sensor: {model: hdl64}
    biases: {preset: all, motion_distortion: {enabled: true}}
    deskew: false
    sequences:
      - {name: s00, path: {kind: stop_and_go, length: 40, speed: 5, stop_seconds: 1, turn_ramp_seconds: 0}}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
