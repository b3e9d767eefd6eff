# Pouring (paper, sec. 4.3): two chained gaps, tilt forward then tilt back upright (the second
# proposal receives the first one's parameters). Continual learning: it starts from the policy
# and data the `twist` flywheel produced, so run `twist` first.
name: pour
task: pour
base_tasks: [bottle_pick_place_top, bottle_pick_place_side]
base_dataset: twist-train
base_checkpoint: twist-policy
target_successes: 20
max_trials: 40
eval_episodes: 25
