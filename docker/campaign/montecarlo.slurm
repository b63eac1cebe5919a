#!/bin/bash
# One Monte Carlo campaign as a Slurm job array: task i runs shard i/N of the same
# campaign (same --runs and --seed, so the same run seeds) into a shared folder. The
# array must be 0..N-1. Submit, then merge once every task has ended (afterany: a shard
# that died leaves its finished rows, and merge names the runs no shard has):
#
#   jid=$(sbatch --parsable --array=0-9 docker/campaign/montecarlo.slurm)
#   sbatch --dependency=afterany:$jid --wrap 'dockline mission merge campaign/shard_* --report campaign/merged'
#
# RUNS, SEED, SCENARIO and CAMPAIGN (the shared folder) come from the environment
# (sbatch --export=ALL,RUNS=200,...); dockline must be on PATH.
#SBATCH --job-name=dockline-montecarlo
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=24:00:00
#SBATCH --output=%x_%A_%a.log
# One task per node: a mission's simulated camera serves on 127.0.0.1, which two tasks on
# one node would share (where user namespaces are allowed, `unshare -rn` gives each its own).
#SBATCH --exclusive
set -euo pipefail
RUNS=${RUNS:-100} SEED=${SEED:-1} SCENARIO=${SCENARIO:-config/scenarios/default.yaml} CAMPAIGN=${CAMPAIGN:-campaign}
exec dockline mission montecarlo --scenario "$SCENARIO" --runs "$RUNS" --seed "$SEED" \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --report "$CAMPAIGN/shard_$SLURM_ARRAY_TASK_ID"
