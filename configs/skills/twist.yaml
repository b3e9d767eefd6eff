# Twisting a bottle cap open, from bottle pick-and-place demos (top and side grasps; paper,
# sec. 4.3): one drz gap ("twist open the cap").
name: twist
task: twist
base_tasks: [bottle_pick_place_top, bottle_pick_place_side]
base_dataset: bottle_pick_place-primitives
target_successes: 20
max_trials: 40
eval_episodes: 25
# The approach runs with the VLM completion check and learned progress ends it only when the
# check agrees; the accepted trials' approaches the VLM judged done are trained on too
# (`keeps_checked`; both beyond the paper, as in pour.yaml). Why: on the twist's failures the
# learned approach ended 5-25 mm off the cap in xy or 6-14 mm low (training seed 1: 6 of 25
# held-out seeds), and where the close then ran to its step limit the hand drifted in pitch and
# tipped the bottle (trial seed 10028: about 30 deg). Same base (78c07d3's),
# fallible `sim`, one acquisition each, retrained at training seeds 0, 1, 2 (c22ae65): without
# them 33 trials to 20 accepted, end-to-end 22, 19, 22 of 25 (mean 84%), top pick-and-place kept
# 41/45; with them 37 trials, 24, 23, 24 (95%), top 38/45 (11, 14, 13).
completion_check:
  labels: ["move gripper above the bottle cap"]
  confirms_progress: true
  keeps_checked: true
# Failure-aware proposals (`--failure-aware`, beyond the paper) are left off: same base
# (e62afba's), fallible `sim`, one run each at bec2d78: 30 trials to 20 accepted and 21/25
# end-to-end with them, 33 and 23/25 without.
