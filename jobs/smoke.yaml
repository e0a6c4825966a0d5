# The smoke job: three short simulated drives at reduced resolution, the whole pipeline in a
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
