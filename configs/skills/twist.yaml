# Twisting a bottle cap open, from bottle pick-and-place demos (top and side grasps; paper,
# sec. 4.3): one drz gap ("twist open the cap").
name: twist
task: twist
base_tasks: [bottle_pick_place_top, bottle_pick_place_side]
base_dataset: bottle_pick_place-primitives
target_successes: 20
max_trials: 40
eval_episodes: 25
# The approach runs with the VLM completion check, and learned progress ends it only when the
# check agrees (beyond the paper, as pour's approaches): on the twist's failures the learned
# approach ended 5-25 mm off the cap in xy or 6-14 mm low (training seed 1: 6 of 25 held-out
# seeds). Same base (78c07d3's), fallible `sim`, one acquisition each, retrained at training
# seeds 0, 1, 2: without the check 33 trials to 20 accepted, twist 22, 19, 22 of 25, then pour
# 24, 24, 21 and twist_then_pour 14, 22, 22; with it 37 trials, twist 22, 25, 21, pour 24, 23, 23,
# twist_then_pour 22, 18, 24. Its checked approaches are not trained on (`keeps_checked`,
# 3a42195): twist 24, 23, 24 then, but pour 24, 24, 19, twist_then_pour 20, 15, 17 and top
# pick-and-place retention 37-38/45 (41-44/45 without).
completion_check:
  labels: ["move gripper above the bottle cap"]
  confirms_progress: true
# Failure-aware proposals (`--failure-aware`, beyond the paper) are left off: same base
# (e62afba's), fallible `sim`, one run each at bec2d78: 30 trials to 20 accepted and 21/25
# end-to-end with them, 33 and 23/25 without.
