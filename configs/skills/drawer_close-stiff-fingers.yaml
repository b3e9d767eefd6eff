# drawer_close with stiff finger joint limits (robot sim-stiff-fingers), from the gripper's
# drawer_open base (recorded with the default limits; a drawer_open demo replayed with the stiff
# ones ended within 1e-7 of it): how the drawer fares when a pressed hand cannot spread its fingers
# past their range. Its datasets and checkpoints carry this name, apart from drawer_close's.
name: drawer_close-stiff-fingers
robot: sim-stiff-fingers
task: drawer_close
base_tasks: [drawer_open]
target_successes: 20
max_trials: 40
eval_episodes: 25
retention_episodes: 10
# `keeps_checked` (beyond the paper, which adds only the gap segments): the accepted trials'
# approaches that the check ended are trained on as well, so the retrained policy learns the
# approach from an open drawer and where it ends. Same base and trials (`benchmarks/flywheel.py
# --keeps-checked / --no-keeps-checked`, fallible `sim`): 24/25 against 21/25 without, and no
# episode undone by the retreat home (2 without).
# `confirms_progress` as well (pour's setting) was measured and left off: the same run with it,
# trials and evaluation, 96 trials to 70 and 23/25 (a dropped plan step, one undone by the retreat).
completion_check:
  labels: ["move gripper to"]
  keeps_checked: true
  consecutive: 3
  check_every: 2
  warmup_steps: 4
