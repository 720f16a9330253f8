#!/bin/bash
# Figs. 4-5 as a Slurm job array of 4 shards; afterwards, on any node:
#   build/release/experiments/asymtre merge --out results/fig4_fig5 results/fig4-shard{0,1,2,3}
# Run from the repository root after one `./run.sh --version` (builds build/release).
#SBATCH --job-name=asymtre-fig4
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
set -euo pipefail
build/release/experiments/asymtre experiment experiments/fig4_fig5.json \
    --out "results/fig4-shard$SLURM_ARRAY_TASK_ID" --shard "$SLURM_ARRAY_TASK_ID/4" --threads 2
