# Degenerate scenes for the odometry (tests/integration/degenerate.sh): the same straight drive
# through the default street world, a smooth tunnel, a bare open field and a highway, at reduced
# resolution; plus four short drives that check the world seed options (per_sequence: different
# worlds for different names; shared: the same world).
name: degenerate
threads: 2
kappa: 5
dataset:
  kind: sim
  sim:
    seed: 11
    sensor: {model: hdl64, azimuth_steps: 900}
    biases: {preset: all, footprint: {rings: 1, rays_per_ring: 4}}
    deskew: true
    sequences:
      - {name: street, path: {kind: straight, length: 48, speed: 12}}
      - {name: tunnel, path: {kind: straight, length: 48, speed: 12}, world: {scene: tunnel}}
      - {name: field, path: {kind: straight, length: 48, speed: 12}, world: {scene: open_field, density: 0}}
      - {name: highway, path: {kind: straight, length: 48, speed: 12}, world: {scene: highway}}
      - {name: seed_a, path: {kind: straight, length: 8, speed: 12}, world: {seed: per_sequence}}
      - {name: seed_b, path: {kind: straight, length: 8, speed: 12}, world: {seed: per_sequence}}
      - {name: shared_a, path: {kind: straight, length: 8, speed: 12}}
      - {name: shared_b, path: {kind: straight, length: 8, speed: 12}, world: {seed: shared}}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
    range_image_columns: 1024
