# Sweeping learned from scooping demos only (paper, sec. 4.4): same approach and lowering,
# the gap is a lateral push across the panel.
name: sweep
task: sweep
base_tasks: [scoop]
target_successes: 10
max_trials: 30
eval_episodes: 5
