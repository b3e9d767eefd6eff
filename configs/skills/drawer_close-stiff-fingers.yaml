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
# The completion check of drawer_close.yaml (why, and what it measured there: that file).
completion_check:
  labels: ["move gripper to"]
  keeps_checked: true
  consecutive: 3
  check_every: 2
  warmup_steps: 4
