# A drive of your own as a folder of scans a sequence (.bin, .pcd or .ply, binary or ASCII, any
# field order): ordered by name or by a times file, ground truth as KITTI or TUM poses. Give the
# root on the command line:
#   debias run jobs/folder-example.yaml --set dataset.root=/data/my-drives
name: folder-example
output: results/folder-example
kappa: 10
dataset:
  kind: folder
  root: /path/to/my-drives           # relative paths below start here
  # Tr: [12 numbers]                 # sensor -> ground-truth (vehicle) frame; identity when unset
  point_time: {unit: auto, reference: auto}   # fields t, time, timestamp or offset_time, when present
  folder:
    sequences:
      - name: morning
        scans: morning/pcd           # 000000.pcd, 000001.pcd, ... (numeric names sort as numbers)
        times: morning/times.txt     # one time a line, or "file time" a line; else rate_hz
        poses: morning/groundtruth.tum   # TUM: associated by time; KITTI: one pose a scan
      - name: evening                # no poses: a test sequence (train/apply flow)
        scans: evening/ply
        rate_hz: 10
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
