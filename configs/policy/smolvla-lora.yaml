# Pretrained SmolVLA base (lerobot/smolvla_base, SmolVLM2-500M backbone) + LoRA on the action
# expert and projections (LeRobot's SmolVLA PEFT defaults). Needs hub access; a GPU is advised.
description: pretrained SmolVLA base + LoRA, two views at 512 (GPU + hub)
type: smolvla
pretrained: lerobot/smolvla_base
needs: [gpu, hub]
policy:
  load_vlm_weights: true
  chunk_size: 50
  n_action_steps: 10
  optimizer_lr: 0.0001
  scheduler_warmup_steps: 500
  scheduler_decay_steps: 20000
peft:
  method_type: LORA
  r: 16
train:
  steps: 20000
  batch_size: 32
  save_freq: 2000
  image_size: 256
  device: cuda
