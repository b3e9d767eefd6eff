# The embedded default: trains from random init on 2 CPU cores, fully offline.
#
# Why film_cnn (insight/policy/film_cnn, a LeRobot policy plugin): the primitive label must steer
# the policy (so ACT/diffusion, which take no language, are out), and on 64x64 frames trained from
# scratch the SmolVLA preset with a tiny local backbone (cpu-smolvla) heads toward the block but
# stops 3.5-12 cm short after 3000 steps (0/50 pick-and-place). Conv features FiLM-modulated by the
# hashed label words and read out as spatial-softmax keypoints locate objects to sub-pixel
# precision, and a step costs a fraction of SmolVLA's, so far more updates fit in the budget.
description: film_cnn, label-FiLM conv encoders + spatial-softmax keypoints, two 64x64 views (CPU, offline)
type: film_cnn
policy:
  chunk_size: 10
  n_action_steps: 2  # re-plan every 2 steps: 16/20 pick-and-place vs 10/20 at 5 (same checkpoint)
  conv_channels: [32, 32, 32]
  num_keypoints: 32
  keypoint_moments: true  # keypoint spread + orientation: the grasp yaw needs which way the block lies
  hidden_dim: 256
  shift_augment: 4
  progress_index: 7  # progress (the 8th action dim) is learned past the segment end too
  # the state's angles as they are (mean/std normalized), not `state_rotation: matrix`: trained with
  # the matrix (df10ba0, bottle base rebuilt), twist scored 25/25 but its learned cap lift after
  # the twist 0/25 (24/25 with the angles), twist_then_pour 5/25 and pour 14/25 (b304a8c)
  state_rotation: euler
  optimizer_lr: 0.001
  scheduler_warmup_steps: 200
  scheduler_decay_steps: 8000
  scheduler_decay_lr: 0.00001
train:
  steps: 8000
  batch_size: 32
  save_freq: 1000
  image_size: 64
  device: cpu
