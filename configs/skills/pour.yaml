# Pouring from bottle pick-and-place demos (paper, sec. 4.3): two chained gaps, tilt forward
# then tilt back upright (the second proposal receives the first one's parameters).
name: pour
task: pour
base_tasks: [bottle_pick_place]
target_successes: 20
max_trials: 40
eval_episodes: 25
