# Sweeping learned from scooping demos only (paper, sec. 4.4): same approach and lowering,
# the gap is a lateral push across the panel.
name: sweep
task: sweep
base_tasks: [scoop]
target_successes: 10
max_trials: 30
eval_episodes: 5
# the retrained policy must still scoop: the lowered hand among the bin's rocks looks like the
# sweep's start, and without lowering episodes from the panel the retrained "lower gripper" drifted
# sideways in the bin (scoop retention 10/15 and 9/15 on the earlier, 0.6-friction panel, from 15/15
# before; with this 15/15 there, 12/15 on the current panel); the VLM-checked lowerings of the
# accepted trials are kept as episodes of that label
completion_check:
  labels: ["lower gripper"]
  keeps_checked: true
