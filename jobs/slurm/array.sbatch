#!/usr/bin/env bash
# Slurm job array: one task per sequence for the per-sequence stages, then one task for the rest.
#   sbatch --array=0-10 jobs/slurm/array.sbatch jobs/kitti-train-cv.yaml /data/kitti/dataset
#   sbatch --dependency=afterok:<array id> jobs/slurm/finish.sbatch jobs/kitti-train-cv.yaml /data/kitti/dataset
#SBATCH --job-name=debias-seq
#SBATCH --cpus-per-task=8
#SBATCH --mem=8G
#SBATCH --time=04:00:00
set -euo pipefail
job=$1 root=$2
seq=$(printf "%02d" "${SLURM_ARRAY_TASK_ID}")
./build/debias run "$job" --set dataset.root="$root" --sequence "$seq" --stages extract,odometry,errors \
  --threads "${SLURM_CPUS_PER_TASK}"
