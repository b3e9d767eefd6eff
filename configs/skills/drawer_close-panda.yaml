# drawer_close on the Franka Panda arm (robot sim-panda): the same task and completion check as
# drawer_close.yaml, with a base of its own, built from drawer-open demos recorded on the arm
# (`bootstrap/drawer_close-panda`), so its datasets and checkpoints never mix with the gripper's.
name: drawer_close-panda
task: drawer_close
base_tasks: [drawer_open]
base_dataset: drawer_open-panda-primitives
robot: sim-panda
target_successes: 20
max_trials: 40
eval_episodes: 25
retention_episodes: 10
# keeps_checked as in drawer_close.yaml; the arm's README row (17/25, 3f99149) predates it
completion_check:
  labels: ["move gripper to"]
  keeps_checked: true
  consecutive: 3
  check_every: 2
  warmup_steps: 4
