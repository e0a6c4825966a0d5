# A small simulated job for the kill-and-resume test.
name: resume
threads: 2
kappa: 2
dataset:
  kind: sim
  sim:
    seed: 11
    sensor: {model: hdl32, azimuth_steps: 900}
    biases: {preset: none}
    sequences:
      - name: r0
        path: {kind: straight, length: 80, speed: 10}
stages:
  extract:
    batch_frames: 4
    range_image_columns: 1024
