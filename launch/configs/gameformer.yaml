# gameformer: GameFormer-Planner as published (ref/gameformer.md §0, §3.3: MCZhi/GameFormer-Planner
# train_predictor.py and Planner/planner.py): encoder 3 x 256, 8 heads, FFN 1024, dropout 0.1,
# 6 modes, 2 interaction levels on top of level 0, without UniPlanner's GFTM, S2D and HFTDN; AdamW
# lr 1e-4, batch 32, 20 epochs, MultiStepLR [10, 12, 14, 16, 18] x 0.5, gradient norm clip 5.
# The "GameFormer" row of the paper's Tables 2-3; "GameFormer + ours" is the same network with
# UniPlanner's three parts on (GFTM and HFTDN phases from launch/configs/paper.yaml's schedules):
#   mpirun -np N build/uniplanner train --config launch/configs/gameformer.yaml
#   mpirun -np N build/uniplanner train --config launch/configs/gameformer.yaml run_dir=runs/gameformer_ours \
#     ablation.gftm=true ablation.s2d=true ablation.hftdn=true
# Then `simulate --planner uniplanner --checkpoint RUN_DIR/final.ckpt` drives either with the
# planning stack (the level-2 predictions feed the occupancy). Needs prepared data in data.dir
# (ref/datasets.md), as paper.yaml; for the synthetic closed-loop world use
# `gen-closed-loop-data --output DIR` and data.dir=DIR.
run_dir: runs/gameformer
seed: 3407                  # train_predictor.py's seed (our streams differ, so not its numbers)
data:
  dir: data/paper
  generate_when_absent: false
model:
  d_model: 256
  heads: 8
  encoder_layers: 3
  ffn_dim: 1024
  dropout: 0.1
  modes: 6
  decoder_levels: 2
ablation:
  gftm: false
  s2d: false
  hftdn: false
s2d:
  threshold: 0.7
dictionary:
  clusters: 2
  bin_resolution: [2.0, 1.0, 0.02, 0.1, 0.1]
retrieval:
  top_k: 9
  groups: 3
  alpha: 0.3
gftm:                       # used only with ablation.gftm=true (paper.yaml's schedule)
  epochs: 50
  batch_size: 1000
  lr: 2.0e-3
  weight_decay: 0.01
  lr_milestones: []
  grad_clip: 0.0
main:
  epochs: 20
  batch_size: 32
  lr: 1.0e-4
  weight_decay: 0.01
  lr_milestones: [10, 12, 14, 16, 18]
  lr_gamma: 0.5
  grad_clip: 5.0
hftdn:                      # used only with ablation.hftdn=true (paper.yaml's schedule)
  epochs: 50
  batch_size: 512
  lr: 1.0e-4
  weight_decay: 0.01
  lr_milestones: []
  grad_clip: 5.0
checkpoint:
  every_steps: 500
  keep_last: 3
dist:                       # data parallelism (docs/distributed.md); in no phase fingerprint
  bucket_bytes: 1048576
  overlap: true
  non_finite: skip
  step_timeout_seconds: 1800
  checksum_every_steps: 500
logging:
  progress_every_steps: 50
  level: info
