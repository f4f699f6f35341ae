# Training configuration of models/traversability.pt (issue 20; models/MODEL.md has the command).
network:
  input: ground
train:
  lr: 0.002
  lr_schedule: cosine
  lr_min: 0.00005
  val_every: 250
  val_scans: 24
  frame_stride: 1
