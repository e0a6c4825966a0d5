# Four short simulated drives for the cv fold units (tests/integration/cv_folds.sh): enough
# sequences that each fold's model selection has three training sequences.
name: folds
threads: 2
kappa: 3
dataset:
  kind: sim
  sim:
    seed: 5
    sensor: {model: hdl32, azimuth_steps: 600}
    biases: {preset: all, footprint: {rings: 1, rays_per_ring: 2}}
    sequences:
      - {name: f0, path: {kind: loop, length: 60, speed: 10}}
      - {name: f1, path: {kind: hills, length: 60, speed: 10}}
      - {name: f2, path: {kind: straight, length: 60, speed: 12}}
      - {name: f3, path: {kind: loop, length: 60, speed: 8}}
stages:
  extract:
    range_image_columns: 768
  cv:
    dofs: [z, pitch]
    gp: {method: exact, restarts: 1, max_iterations: 50}
