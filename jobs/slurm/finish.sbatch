#!/usr/bin/env bash
# After the array: cross-validation, correction, model, report (one node).
#SBATCH --job-name=debias-cv
#SBATCH --cpus-per-task=16
#SBATCH --mem=32G
#SBATCH --time=02:00:00
set -euo pipefail
job=$1 root=$2
./build/debias run "$job" --set dataset.root="$root" --stages cv,correct,train,apply,report --threads "${SLURM_CPUS_PER_TASK}"
