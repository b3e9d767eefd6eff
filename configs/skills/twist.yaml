# Twisting a bottle cap open, from bottle pick-and-place demos (top and side grasps; paper,
# sec. 4.3): one drz gap ("twist open the cap").
name: twist
task: twist
base_tasks: [bottle_pick_place_top, bottle_pick_place_side]
base_dataset: bottle_pick_place-primitives
target_successes: 20
max_trials: 40
eval_episodes: 25
# Failure-aware proposals (`--failure-aware`, beyond the paper) are left off: same base
# (e62afba's), fallible `sim`, one run each at bec2d78: 30 trials to 20 accepted and 21/25
# end-to-end with them, 33 and 23/25 without.
