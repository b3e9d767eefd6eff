# The paper's setting (Appendix A): pi0.5 fine-tuned with LoRA on the VLM backbone and the action
# expert, two 224x224 views, EE deltas + absolute gripper + the progress channel (8-D action).
# Needs a GPU and hub access (lerobot/pi05_base weights and the paligemma tokenizer).
description: pi0.5 + LoRA (backbone + action expert), two 224x224 views (GPU + hub)
type: pi05
pretrained: lerobot/pi05_base
needs: [gpu, hub]
policy:
  paligemma_variant: gemma_2b
  action_expert_variant: gemma_300m
  dtype: bfloat16
  image_resolution: [224, 224]
  chunk_size: 50
  n_action_steps: 10
  gradient_checkpointing: true
  optimizer_lr: 0.0001
  scheduler_warmup_steps: 500
  scheduler_decay_steps: 20000
peft:
  method_type: LORA
  r: 16
  lora_alpha: 32
  # LoRA on the PaliGemma language model (backbone) and on the gemma action expert, plus the
  # action/state projections (LeRobot's pi05 defaults cover only the expert and projections).
  target_modules: '(.*\.(language_model|gemma_expert)\..*\.(q|k|v|o)_proj|model\.(action_in_proj|action_out_proj|time_mlp_in|time_mlp_out))'
train:
  steps: 20000
  batch_size: 32
  save_freq: 2000
  image_size: 224
  device: cuda
