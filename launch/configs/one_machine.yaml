# one_machine: the larger closed-loop run, one to two hours of training on one 2-core machine
# (launch/configs/quickstart.yaml at 4x the width and 3 layers, on 13 x 96 closed-loop scenarios x
# 16 scenes = 19,968 training scenes, 20 main epochs):
#   CONFIG=launch/configs/one_machine.yaml DATA_ARGS="--train-per-type 96 --samples 16 --pairs 8192" \
#     launch/scripts/run_quickstart.sh
# Expected scores: not measured (the session that wrote it could not run it on a shared machine).
run_dir: runs/one_machine
seed: 7
data:
  dir: data/one_machine_closed_loop  # prepared by gen-closed-loop-data (run_quickstart.sh)
  generate_when_absent: false
  train_scenes: 192                  # data.* below: for synthetic data only, unused here
  heldout_scenes: 32
  pairs: 8192
  heldout_pairs: 128
model:
  d_model: 128
  heads: 8
  encoder_layers: 3
  ffn_dim: 512
  dropout: 0.1
  modes: 6
  decoder_levels: 0
ablation:
  gftm: true
  s2d: true
  hftdn: true
s2d:
  threshold: 0.7
dictionary:
  clusters: 2
  bin_resolution: [2.0, 1.0, 0.02, 0.1, 0.1]
retrieval:
  top_k: 9
  groups: 3
  alpha: 0.3
gftm:
  epochs: 20
  batch_size: 128
  lr: 2.0e-3
  weight_decay: 0.01
  lr_milestones: [15]
  lr_gamma: 0.5
  grad_clip: 0.0
main:
  epochs: 20
  batch_size: 32
  lr: 5.0e-4
  weight_decay: 0.01
  lr_milestones: [12, 16, 18]
  lr_gamma: 0.5
  grad_clip: 5.0
hftdn:
  epochs: 4
  batch_size: 32
  lr: 5.0e-4
  weight_decay: 0.01
  lr_milestones: []
  lr_gamma: 0.5
  grad_clip: 5.0
checkpoint:
  every_steps: 500
  keep_last: 3
dist:                       # data parallelism (docs/distributed.md); in no phase fingerprint
  bucket_bytes: 1048576     # gradient all-reduce bucket size
  overlap: true             # start each bucket's all-reduce during backward
  non_finite: skip          # a NaN/Inf loss or gradient on any rank: skip the step on every rank, or stop
  step_timeout_seconds: 1800  # watchdog: abort the job (naming rank and step) when one step takes longer
  checksum_every_steps: 500  # cross-rank parameter checksum period (and at every phase end)
logging:
  progress_every_steps: 50
  level: info
