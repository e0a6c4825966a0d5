# Degenerate scenes at full resolution: the same 300 m straight drive through the street world (the
# control), a smooth tunnel, a bare open field and a highway, each world of its own
# (world.seed: per_sequence). For the odometry's degeneracy handling; results/sim/degenerate.md
# holds the reduced-resolution numbers of tests/integration/jobs/degenerate.yaml.
#   debias run jobs/sim-degenerate.yaml --stages extract,odometry,errors
name: sim-degenerate
output: results/sim-degenerate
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
      - {name: street, path: {kind: straight, length: 300, speed: 12}}
      - {name: tunnel, path: {kind: straight, length: 300, speed: 12}, world: {scene: tunnel}}
      - {name: field, path: {kind: straight, length: 300, speed: 12}, world: {scene: open_field, density: 0}}
      - {name: highway, path: {kind: straight, length: 300, speed: 25}, world: {scene: highway}}
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
