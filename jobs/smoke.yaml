# The smoke job: four short simulated drives with ground truth and one without, at reduced
# resolution; the whole pipeline (cross-validation, and train/apply for the one without) in a
# few minutes on two cores. The README's first command runs it; CI checks its report.
name: smoke
output: results/smoke
threads: 0
kappa: 5
dataset:
  kind: sim
  sim:
    seed: 7
    sensor:
      model: hdl64
      azimuth_steps: 900        # reduced resolution (full: 2000)
    biases:
      preset: all               # calibration, footprint, range walk, motion distortion
      footprint:
        rings: 1
        rays_per_ring: 4
    deskew: true                # like the KITTI release
    sequences:
      - name: s00
        path: {kind: loop, length: 300, speed: 8}
      - name: s01
        path: {kind: hills, length: 300, speed: 10}
      - name: s02
        path: {kind: straight, length: 300, speed: 12}
      - name: s03
        path: {kind: loop, length: 300, speed: 11}
      - name: t00                 # no ground truth: corrected by the trained model (train/apply)
        path: {kind: hills, length: 120, speed: 9}
        ground_truth: false
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
    range_image_columns: 1024   # matches the reduced azimuth resolution
  odometry:
    max_iterations: 30
  cv:
    dofs: [z, roll, pitch]
    gp:
      method: exact
      restarts: 2
      max_iterations: 100
