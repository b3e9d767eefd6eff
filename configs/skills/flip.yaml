# Block flip learned from pick-and-place demos only (paper, sec. 4.1): the gap is a
# single rotation of the grasped block about one gripper axis.
name: flip
task: flip
base_tasks: [pick_place]
target_successes: 20
max_trials: 60
eval_episodes: 25
retention_episodes: 10
retrain_steps: 2000
