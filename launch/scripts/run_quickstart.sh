#!/usr/bin/env bash
# The README's main job: install and build (launch/scripts/setup.sh), then train the whole
# UniPlanner pipeline on launch/configs/quickstart.yaml with 2 MPI ranks on synthetic data
# (generated into data/quickstart when absent), ending with the results table.
#   launch/scripts/run_quickstart.sh                 fresh run (removes runs/quickstart first)
#   RESUME=1 launch/scripts/run_quickstart.sh        continue / skip what runs/quickstart holds
#   RANKS=4 launch/scripts/run_quickstart.sh key=value ...   more ranks, config overrides
set -euo pipefail
cd "$(dirname "$0")/../.."
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
launch/scripts/setup.sh
ranks=${RANKS:-2}
if [ "${RESUME:-0}" != 1 ]; then rm -rf runs/quickstart; fi
start=$(date +%s)
mpirun -np "$ranks" --oversubscribe --bind-to none --mca mpi_yield_when_idle 1 build/uniplanner train \
  --config launch/configs/quickstart.yaml "$@"
echo "quickstart wall time: $(( $(date +%s) - start )) s on $ranks ranks ($(nproc --all) cores)"
echo "results table: runs/quickstart/results.md; final checkpoint: runs/quickstart/final.ckpt"
build/uniplanner checkpoint inspect runs/quickstart/final.ckpt | tail -n 1
