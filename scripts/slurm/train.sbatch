#!/bin/bash
# Data-parallel `cohex train` on Slurm: one rank per task, torchrun's variables set
# from Slurm's, rank 0's host as the rendezvous. Submit from the checkout (a folder every node
# sees, so that ranks > 0 can read rank 0's checkpoints on --resume):
#   sbatch --nodes=2 --ntasks-per-node=1 --cpus-per-task=16 scripts/slurm/train.sbatch CONFIG
#SBATCH --job-name=cohex-train
#SBATCH --time=12:00:00
set -euo pipefail
config=${1:?usage: sbatch ... scripts/slurm/train.sbatch CONFIG [--resume]}
shift
MASTER_ADDR=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n 1)
export MASTER_ADDR
export MASTER_PORT=${MASTER_PORT:-29500}
export WORLD_SIZE=$SLURM_NTASKS
# Each task computes its own rank from Slurm's (srun starts one shell per task).
srun --kill-on-bad-exit=1 bash -c '
  export RANK=$SLURM_PROCID LOCAL_RANK=$SLURM_LOCALID LOCAL_WORLD_SIZE=$SLURM_NTASKS_PER_NODE
  exec build/cohex --threads "${SLURM_CPUS_PER_TASK:-0}" train --config "$0" "$@"' \
  "$config" "$@"
