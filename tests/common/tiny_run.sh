# Shared by the train scripts in tests/: the tiny pipeline configuration and helpers.
# Source it; needs UNIPLANNER_BIN and UNIPLANNER_SOURCE_DIR (ctest sets both).
TINY_OVERRIDES=(
  data.train_scenes=8 data.heldout_scenes=4 data.pairs=96 data.heldout_pairs=16
  model.d_model=16 model.heads=2 model.ffn_dim=32 model.modes=2
  gftm.epochs=2 gftm.batch_size=16 gftm.lr_milestones=[] main.epochs=2 main.batch_size=4
  hftdn.epochs=2 hftdn.batch_size=4 retrieval.top_k=3 retrieval.groups=1
  model.encoder_layers=1 model.decoder_levels=0 data.generate_when_absent=true
  checkpoint.every_steps=1 checkpoint.keep_last=2 logging.progress_every_steps=1000
)
MPIRUN=(mpirun -np 2 --oversubscribe --allow-run-as-root --bind-to none)
export OMP_NUM_THREADS=1

# tiny_train RUN_DIR DATA_DIR [more overrides]: the pipeline under 2 ranks.
tiny_train() {
  local run_dir=$1 data_dir=$2
  shift 2
  "${MPIRUN[@]}" "$UNIPLANNER_BIN" train --config "$UNIPLANNER_SOURCE_DIR/launch/configs/quickstart.yaml" \
    "${TINY_OVERRIDES[@]}" run_dir="$run_dir" data.dir="$data_dir" "$@"
}

# params_of CHECKPOINT: its params_sha256.
params_of() {
  "$UNIPLANNER_BIN" checkpoint inspect "$1" | tail -n 1 | sed 's/^params_sha256=//'
}

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
