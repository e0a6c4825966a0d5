# The six real KITTI snippets that ship in ../shared/data (10 frames each, full resolution).
# Too short for the 100 m segments of the KITTI metric; the report scores them by one-frame RPE.
name: kitti-snippets
output: results/kitti-snippets
kappa: 2
dataset:
  kind: kitti
  root: ../shared/data/kitti-snippets
  sequences: ["00", "01", "02", "03", "04", "05"]
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
  cv:
    gp:
      method: exact
      restarts: 1
