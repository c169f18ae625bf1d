#!/usr/bin/env bash
# Slurm batch script: UniPlanner training on several nodes, requeued until the run finishes.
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

# A stop request (USR1 from --signal=B:USR1@..., `scancel --signal=USR1 --batch`, or TERM from a
# preemption) becomes SIGUSR1 to mpirun, which forwards it to every rank at once; each rank
# checkpoints at its next step boundary and exits 0. SIGTERM is not passed on as SIGTERM: Open MPI
# 4.1's mpirun answers SIGTERM by killing the ranks about a second later (cluster/README.md).
mpirun_pid=
stop_signal_arrived=0
ask_ranks_to_checkpoint() {
  echo "uniplanner.sbatch: SIG$1 received, asking every rank to checkpoint"
  stop_signal_arrived=1
  [ -n "$mpirun_pid" ] && kill -USR1 "$mpirun_pid" 2>/dev/null || true
}
trap 'ask_ranks_to_checkpoint USR1' USR1
trap 'ask_ranks_to_checkpoint TERM' TERM

# mpirun reads the allocation from Slurm (no hostfile needed inside sbatch).
mpirun --bind-to core --map-by "ppr:${SLURM_NTASKS_PER_NODE:-1}:node" \
  "$binary" train --config "$config" "$@" &
mpirun_pid=$!

# `wait` also returns, with 128 + the signal's number, when a trapped signal arrives; mpirun is
# then still checkpointing (or finished but not yet collected), so wait for it again. A status of
# 128 or less is mpirun's own even if a signal came just after it.
status=
while [ -z "$status" ]; do
  stop_signal_arrived=0
  code=0
  wait "$mpirun_pid" || code=$?
  if [ "$stop_signal_arrived" = 0 ] || [ "$code" -le 128 ]; then status=$code; fi
done

run_dir=$("$binary" train --config "$config" "$@" --print-config | sed -n 's/^run_dir=//p')
if [ "$status" = 0 ] && [ ! -f "$run_dir/final.ckpt" ]; then
  echo "uniplanner.sbatch: checkpointed before finishing; requeueing job $SLURM_JOB_ID"
  scontrol requeue "$SLURM_JOB_ID"
fi
exit "$status"
