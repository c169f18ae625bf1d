#!/usr/bin/env bash
# The README's main job: install and build the program (launch/scripts/setup.sh uniplanner), make
# the closed-loop world's training scenes (gen-closed-loop-data: the simulator's scenarios with
# seeds disjoint from the evaluation splits), train the whole UniPlanner pipeline on them with 2 MPI
# ranks (launch/configs/quickstart.yaml), then drive the trained network in closed loop, ending
# with one table: log replay, IDM, PDM-Closed, UniPlanner raw and UniPlanner with GameFormer-
# Planner's stack, NR-CLS and R-CLS on synth-random and synth-hard (closed_loop_table.sh).
#   launch/scripts/run_quickstart.sh                 fresh run (removes the run directory first)
#   RESUME=1 launch/scripts/run_quickstart.sh        continue / skip what the run directory holds
#   RANKS=4 launch/scripts/run_quickstart.sh key=value ...   more ranks, config overrides
#   CONFIG=launch/configs/one_machine.yaml DATA_ARGS="--train-per-type 96 --samples 16" \
#     launch/scripts/run_quickstart.sh               the larger run (one to two hours, see that file)
set -euo pipefail
cd "$(dirname "$0")/../.."
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
config=${CONFIG:-launch/configs/quickstart.yaml}
read -r -a data_args <<<"${DATA_ARGS:---train-per-type 48 --samples 8}"
ranks=${RANKS:-2}
start=$(date +%s)
stage() { echo "[quickstart +$(( $(date +%s) - start ))s] $*"; }

launch/scripts/setup.sh uniplanner
setting() {  # the resolved value of config key $1 (with the command line's overrides)
  build/uniplanner train --config "$config" "${@:2}" --print-config | awk -F= -v k="$1" '$1 == k { print $2 }'
}
run_dir=$(setting run_dir "$@")
data_dir=$(setting data.dir "$@")

# The training scenes: made once per set of options (closed_loop_data.txt records them).
options="${data_args[*]}"
if ! grep -qxF "options: $options" "$data_dir/options.txt" 2>/dev/null; then
  stage "making the closed-loop training scenes in $data_dir ($options)"
  rm -rf "$data_dir"
  build/uniplanner gen-closed-loop-data --output "$data_dir" "${data_args[@]}"
  echo "options: $options" >"$data_dir/options.txt"
fi

if [ "${RESUME:-0}" != 1 ]; then rm -rf "$run_dir"; fi
stage "training $config into $run_dir on $ranks ranks"
train_start=$(date +%s)
mpirun -np "$ranks" --oversubscribe --bind-to none --mca mpi_yield_when_idle 1 build/uniplanner train \
  --config "$config" "$@"
stage "training took $(( $(date +%s) - train_start )) s; results table: $run_dir/results.md"
build/uniplanner checkpoint inspect "$run_dir/final.ckpt" | tail -n 1

RANKS=$ranks launch/scripts/closed_loop_table.sh "$run_dir"
stage "done: quickstart wall time $(( $(date +%s) - start )) s on $ranks ranks ($(nproc --all) cores)"
