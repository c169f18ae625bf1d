# quickstart: the whole UniPlanner pipeline, sized for about 10 minutes of training on 2 cores, on
# the closed-loop world's scenes (launch/scripts/run_quickstart.sh makes them with
# `gen-closed-loop-data --output data/quickstart_closed_loop --train-per-type 48 --samples 8`:
# 13 types x 48 scenarios x 8 scenes, seeds disjoint from synth-random and synth-hard), so the
# network is trained on what `simulate` shows it:
#   mpirun -np 2 build/uniplanner train --config launch/configs/quickstart.yaml
# Any key can be overridden on the command line: ... train --config X gftm.epochs=3 run_dir=runs/b
run_dir: runs/quickstart
seed: 7
data:
  dir: data/quickstart_closed_loop   # prepared by gen-closed-loop-data (run_quickstart.sh)
  generate_when_absent: false
  train_scenes: 192                  # data.* below: for synthetic data only, unused here
  heldout_scenes: 32
  pairs: 2048
  heldout_pairs: 128
model:
  d_model: 64
  heads: 4
  encoder_layers: 2
  ffn_dim: 128
  dropout: 0.0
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
  epochs: 8
  batch_size: 64
  lr: 2.0e-3
  weight_decay: 0.01
  lr_milestones: [6]
  lr_gamma: 0.5
  grad_clip: 0.0
main:
  epochs: 10
  batch_size: 32
  lr: 1.0e-3
  weight_decay: 0.01
  lr_milestones: [7]
  lr_gamma: 0.5
  grad_clip: 5.0
hftdn:
  epochs: 2
  batch_size: 32
  lr: 1.0e-3
  weight_decay: 0.01
  lr_milestones: []
  lr_gamma: 0.5
  grad_clip: 5.0
checkpoint:
  every_steps: 100
  keep_last: 3
dist:                       # data parallelism (docs/distributed.md); in no phase fingerprint
  bucket_bytes: 1048576     # gradient all-reduce bucket size
  overlap: true             # start each bucket's all-reduce during backward
  non_finite: skip          # a NaN/Inf loss or gradient on any rank: skip the step on every rank, or stop
  step_timeout_seconds: 600  # watchdog: abort the job (naming rank and step) when one step takes longer
  checksum_every_steps: 100  # cross-rank parameter checksum period (and at every phase end)
logging:
  progress_every_steps: 25
  level: info
