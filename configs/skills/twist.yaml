# Twisting a bottle cap open, from bottle pick-and-place demos (paper, sec. 4.3): a drz gap.
name: twist
task: twist
base_tasks: [bottle_pick_place]
target_successes: 20
max_trials: 40
eval_episodes: 25
