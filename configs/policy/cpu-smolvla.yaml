# SmolVLA from random init on 2 CPU cores, offline (the default before film_cnn; see cpu-small.yaml).
#
# Why SmolVLA with a tiny local backbone: it is LeRobot's language-conditioned policy whose VLM is
# loaded by name through transformers' Auto* classes, so a ~1M-parameter SmolVLM built locally
# (byte-level BPE tokenizer, no merges, + processor; see insight/policy/backbone.py) stands in for
# the 500M hub model with `load_vlm_weights: false`. The primitive label reaches the policy as the
# language prompt exactly as in the GPU presets, and the flow-matching action expert, chunking and
# normalisation are LeRobot's own. pi0.5's smallest variant is ~1.9B parameters and needs the
# paligemma tokenizer from the hub; ACT/diffusion take no language, so they cannot be steered by
# primitive label. Measured here: ~0.05 s per step at batch 8 with two 64x64 views.
description: SmolVLA (the previous default), tiny local SmolVLM backbone, random init, two 64x64 views (CPU, offline)
type: smolvla
backbone:
  hidden_size: 96
  num_layers: 4
  num_heads: 4
  vision_hidden_size: 96
  vision_layers: 2
  image_size: 64
  patch_size: 8
  scale_factor: 2
policy:
  load_vlm_weights: false
  num_vlm_layers: 4
  resize_imgs_with_padding: [64, 64]
  chunk_size: 10
  n_action_steps: 5
  max_state_dim: 8
  max_action_dim: 8
  freeze_vision_encoder: false  # random init: every part must learn
  train_expert_only: false
  tokenizer_max_length: 24
  optimizer_lr: 0.0005
  scheduler_warmup_steps: 100
  scheduler_decay_steps: 3000
  scheduler_decay_lr: 0.00005
train:
  steps: 3000
  batch_size: 16
  save_freq: 500
  image_size: 64
  device: cpu
