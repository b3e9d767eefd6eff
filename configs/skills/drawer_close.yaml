# Drawer close learned from drawer-open demos only (paper, sec. 4.2). The approach primitive
# starts from an out-of-distribution state (drawer open), so a VLM completion check with
# temporal voting ends it and hands over to the "push the drawer closed" gap, in trials and in
# the final evaluation as in the paper (`in_evaluation`, default true; retention never uses it).
name: drawer_close
task: drawer_close
base_tasks: [drawer_open]
target_successes: 20
max_trials: 40
eval_episodes: 25
retention_episodes: 10
completion_check:
  labels: ["move gripper to"]
  consecutive: 3
  check_every: 2
  warmup_steps: 4
