#!/usr/bin/env bash
# Slurm batch script: UniPlanner training on several nodes, resubmitted until the run finishes.
#   sbatch --nodes=4 --ntasks-per-node=8 cluster/uniplanner.sbatch launch/configs/paper.yaml run_dir=/shared/runs/paper
# Every path and size comes from the command line or the environment; nothing is hard-coded.
#SBATCH --job-name=uniplanner
#SBATCH --time=24:00:00
#SBATCH --cpus-per-task=1
#SBATCH --signal=B:USR1@300      # 5 min before the time limit: USR1 to this script (see trap below)
#SBATCH --requeue
#SBATCH --output=uniplanner-%j.out
set -euo pipefail
config=${1:?usage: sbatch cluster/uniplanner.sbatch CONFIG.yaml [key=value ...]}
shift
source_dir=${UNIPLANNER_SOURCE_DIR:-$SLURM_SUBMIT_DIR}
binary=${UNIPLANNER_BIN:-$source_dir/build/uniplanner}
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

# Slurm signals the batch shell; mpirun forwards SIGUSR1 to every rank, which checkpoints at its
# next step boundary and exits 0. Then the job requeues itself and resumes from that checkpoint.
mpirun_pid=
forward_usr1() {
  echo "uniplanner.sbatch: SIGUSR1 received, asking every rank to checkpoint"
  [ -n "$mpirun_pid" ] && kill -USR1 "$mpirun_pid"
}
trap forward_usr1 USR1

# mpirun reads the allocation from Slurm (no hostfile needed inside sbatch).
mpirun --bind-to core --map-by "ppr:${SLURM_NTASKS_PER_NODE:-1}:node" \
  "$binary" train --config "$config" "$@" &
mpirun_pid=$!
status=0
wait "$mpirun_pid" || status=$?
# `wait` returns early when the trap runs; wait again for mpirun to finish its checkpoint.
while kill -0 "$mpirun_pid" 2>/dev/null; do wait "$mpirun_pid" || status=$?; done

run_dir=$("$binary" train --config "$config" "$@" --print-config | sed -n 's/^run_dir=//p')
if [ "$status" = 0 ] && [ ! -f "$run_dir/final.ckpt" ]; then
  echo "uniplanner.sbatch: checkpointed before finishing; requeueing job $SLURM_JOB_ID"
  scontrol requeue "$SLURM_JOB_ID"
fi
exit "$status"
