# paper: the sizes and schedules of the UniPlanner paper (ref/uniplanner.md §3-§7): GameFormer encoder
# 3 x 256 with 8 heads, batch 1000 / 196 / 512, lr 2e-3 / 2e-4 / 1e-4, 50 epochs per phase.
# Needs the real datasets prepared into data.dir (ref/datasets.md); on a cluster see cluster/README.md.
run_dir: runs/paper
seed: 7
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
  epochs: 50
  batch_size: 1000
  lr: 2.0e-3
  weight_decay: 0.01
  lr_milestones: []
  grad_clip: 0.0
main:
  epochs: 50
  batch_size: 196
  lr: 2.0e-4
  weight_decay: 0.01
  lr_milestones: [20, 25, 30, 35, 40, 45]   # [choice] GameFormer's MultiStepLR [10..18]/20 epochs, stretched to 50
  lr_gamma: 0.5
  grad_clip: 5.0
hftdn:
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
  bucket_bytes: 1048576     # gradient all-reduce bucket size
  overlap: true             # start each bucket's all-reduce during backward
  non_finite: skip          # a NaN/Inf loss or gradient on any rank: skip the step on every rank, or stop
  step_timeout_seconds: 1800  # watchdog: abort the job (naming rank and step) when one step takes longer
  checksum_every_steps: 500  # cross-rank parameter checksum period (and at every phase end)
logging:
  progress_every_steps: 50
  level: info
