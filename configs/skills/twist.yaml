# Twisting a bottle cap open, from bottle pick-and-place demos (top and side grasps; paper,
# sec. 4.3): one drz gap ("twist open the cap").
name: twist
task: twist
base_tasks: [bottle_pick_place_top, bottle_pick_place_side]
base_dataset: bottle_pick_place-primitives
target_successes: 20
max_trials: 40
eval_episodes: 25
# The approach runs with learned termination only. Measured and not kept (3a42195): pour's
# pattern on it, the VLM completion check confirming learned progress and the checked
# approaches trained on (`completion_check: {labels: ["move gripper above the bottle cap"],
# confirms_progress: true, keeps_checked: true}`). Same base (78c07d3's), fallible `sim`, one
# acquisition each, retrained at training seeds 0, 1, 2: twist 24, 23, 24 of 25 with it against
# 22, 19, 22 without, but downstream the chain lost: pour from that twist 24, 24, 19 (against
# 24, 24, 21), twist_then_pour 20, 15, 17 (against 14, 22, 22), and top pick-and-place retention
# 38/45 after twist and 37/45 after pour (against 41/45 and 43/45).
# Failure-aware proposals (`--failure-aware`, beyond the paper) are left off: same base
# (e62afba's), fallible `sim`, one run each at bec2d78: 30 trials to 20 accepted and 21/25
# end-to-end with them, 33 and 23/25 without.
