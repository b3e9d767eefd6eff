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
# accepted trials are kept as episodes of that label. The approach to the panel is out of the
# scoop demos' distribution too (the paper checks such "move to" steps): from the scoop base
# rebuilt at 43219bc, learned progress hovered at 0.8-0.9 above the panel and the hand drifted, the
# approach's done check passing on 13 of 25 (14/25 end-to-end); checking it as well, in evaluation
# only on that run's checkpoint, 21/25 on fresh seeds 950000-950024 (15/25 without); the flywheel
# with it from the same base, 23/25
completion_check:
  labels: ["move gripper above the rocks", "lower gripper"]
  keeps_checked: true
